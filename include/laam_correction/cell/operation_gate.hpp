// Who may use the robot: one build or manual operation at a time; while a build is paused the
// manual steps (scan, plan, execute a correction) run, and the build waits for them before it
// resumes. The CellSupervisor's operator services answer with these replies.
#pragma once

#include <atomic>
#include <functional>
#include <string>

namespace laam {

/// An operator service's answer (std_srvs/Trigger).
struct GateReply {
  bool success = false;  ///< done / allowed
  std::string message;   ///< what happened, or why not
};

/// The robot's one-at-a-time rule for builds, manual steps and pause / resume (thread-safe).
class OperationGate {
 public:
  /// Claims the robot for a build (and clears a stale pause); false when anything else runs.
  bool beginBuild();
  /// Releases the build's claim.
  void endBuild() { busy_ = false; }
  /// ~pause: holds the running build before its next layer or step; build_active: a build runs.
  GateReply pause(bool build_active);
  /// ~resume: lets a paused build continue.
  GateReply resume();
  /// True while the build must wait: paused, or a manual step runs during the pause.
  bool holding() const { return paused_ || manual_running_; }
  /// Runs `step` as the manual operation `what` ("scan", ...) if allowed now: idle, or during a
  /// pause. The reply carries step's message, or "cannot <what>: " and the reason or its error.
  GateReply manual(const std::string& what, bool build_active, const std::function<std::string()>& step);

 private:
  std::atomic<bool> busy_{false}, paused_{false};
  std::atomic<bool> manual_running_{false};  // a manual step runs while the build is paused
};

}  // namespace laam
