#include "laam_correction/cell/operation_gate.hpp"

#include <exception>

namespace laam {

bool OperationGate::beginBuild() {
  if (busy_.exchange(true)) return false;
  paused_ = false;
  return true;
}

GateReply OperationGate::pause(bool build_active) {
  GateReply r;
  r.success = build_active;
  if (r.success) paused_ = true;
  r.message = r.success ? "paused: the build holds before its next layer or step (the running layer finishes)"
                        : "no build is running";
  return r;
}

GateReply OperationGate::resume() {
  GateReply r;
  r.success = paused_.exchange(false);
  r.message = r.success ? "resumed" : "the build was not paused";
  return r;
}

GateReply OperationGate::manual(const std::string& what, bool build_active, const std::function<std::string()>& step) {
  GateReply r;
  // Idle, or a paused build (its thread waits while holding(), which also covers this step).
  const bool during_pause = paused_ && build_active;
  if (during_pause) {
    if (manual_running_.exchange(true)) {
      r.message = "cannot " + what + ": another manual step is running";
      return r;
    }
    if (!paused_) {  // resumed meanwhile
      manual_running_ = false;
      r.message = "cannot " + what + ": the build was resumed";
      return r;
    }
  } else if (busy_.exchange(true)) {
    r.message = "cannot " + what + ": a build is running (pause it first) or another operation is";
    return r;
  }
  try {
    r.message = step();
    r.success = true;
  } catch (const std::exception& e) {
    r.success = false;
    r.message = "cannot " + what + ": " + e.what();
  }
  if (during_pause)
    manual_running_ = false;
  else
    busy_ = false;
  return r;
}

}  // namespace laam
