// RapidTask: interrupts (CONNECT, ITimer, ISignalDO, IDelete and their TRAP routines), StopMove /
// StartMove, ErrWrite and event routines (see rapid_interpreter.hpp). A TRAP or an event routine
// runs at once, between two motion cycles, as on the IRC5: it cannot move the robot, and the
// outputs it sets switch immediately (not synchronised with the path).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "interpreter_internal.hpp"

namespace laam {
namespace rapid {

using namespace detail;

namespace {
const char* const kEvents[] = {"START", "RESTART", "STOP", "QSTOP", "RESET"};
}  // namespace

void RapidTask::setEventRoutine(const std::string& event, const std::string& routine) {
  std::string e = event;
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  if (std::find(std::begin(kEvents), std::end(kEvents), e) == std::end(kEvents))
    throw std::invalid_argument("unknown RAPID event '" + event + "' (START, RESTART, STOP, QSTOP, RESET)");
  if (routine.empty())
    event_routines_.erase(e);
  else
    event_routines_[e] = routine;
}

bool RapidTask::endOfBlock(Frame& f) {
  if (!f.loop) return false;
  const Statement& ls = *f.loop;
  if (ls.kind == Statement::Kind::For) {
    f.loop_value += f.loop_step;
    if ((f.loop_step > 0 && f.loop_value <= f.loop_to + 1e-9) ||
        (f.loop_step < 0 && f.loop_value >= f.loop_to - 1e-9)) {
      f.pc = 0;
      return true;
    }
    return false;
  }
  if (eval(*ls.condition).boolean) {
    f.pc = 0;
    return true;
  }
  return false;
}

void RapidTask::runRoutineNow(std::size_t module, const Routine& r) {
  const std::size_t depth = frames_.size();
  const bool was_instant = instant_;
  instant_ = true;
  frames_.push_back(Frame{module, &r.body, 0, nullptr, "", 0, 0, 1, true, r.name});
  int guard = 0;
  try {
    while (frames_.size() > depth && !exit_requested_) {
      if (++guard > 100000) throw RapidError("", r.line, "routine " + r.name + " does not end (endless loop?)");
      Frame& f = frames_.back();
      if (f.pc >= f.body->size()) {
        if (!endOfBlock(f)) frames_.pop_back();
        continue;
      }
      const Statement& s = (*f.body)[f.pc++];
      executeStatement(s);
    }
  } catch (...) {
    if (frames_.size() > depth) frames_.resize(depth);
    instant_ = was_instant;
    throw;
  }
  if (frames_.size() > depth) frames_.resize(depth);
  instant_ = was_instant;
}

void RapidTask::runEvent(const std::string& event) {
  const auto it = event_routines_.find(event);
  if (it == event_routines_.end()) return;
  for (std::size_t k = 0; k < modules_.size(); ++k) {
    for (const auto& r : modules_[k].routines) {
      if (r.local || r.trap || lower(r.name) != lower(it->second)) continue;
      try {
        runRoutineNow(k, r);
      } catch (const RapidError& e) {
        // The event routine failed: the IRC5 logs it; the program stays where it is.
        if (on_elog)
          on_elog(3, "Event routine error",
                  event + " routine " + r.name + " line " + std::to_string(e.line()) + ": " + e.reason());
      }
      exit_requested_ = false;
      return;
    }
  }
  // Not loaded (e.g. no program): the controller only warns.
  if (on_elog) on_elog(2, "Event routine not found", event + " event routine " + it->second + " is not in the task");
}

void RapidTask::clearInterrupts() {
  connected_.clear();
  timers_.clear();
  signal_interrupts_.clear();
  pending_interrupts_.clear();
  halted_ = false;
  exit_requested_ = false;
}

void RapidTask::raiseError(const std::string& reason) {
  const bool was_running = state_ == State::Running;
  fail(pointerLine(), reason);
  if (was_running) afterStopped();
}

void RapidTask::afterStopped() {
  runEvent("STOP");
  if (outputs_off_on_stop_)
    for (auto& [name, v] : outputs_)
      if (v != 0) setOutputEvent(name, 0);
}

void RapidTask::serviceInterrupts() {
  auto trap = [&](int intno) {
    const auto it = connected_.find(intno);
    if (it == connected_.end()) return;
    runRoutineNow(it->second.first, *it->second.second);
    if (exit_requested_) {
      // EXIT in a TRAP: the program ends here, the robot stops, main must be started anew.
      queue_.clear();
      frames_.clear();
      frames_ready_ = false;
      program_done_ = false;
      stop_requested_ = false;
      state_ = State::Stopped;
      clearInterrupts();
      if (on_program_end) on_program_end();
    }
  };
  while (!pending_interrupts_.empty() && state_ == State::Running) {
    const int n = pending_interrupts_.front();
    pending_interrupts_.pop_front();
    trap(n);
  }
  for (std::size_t k = 0; k < timers_.size() && state_ == State::Running; ++k) {
    if (time_ + 1e-9 < timers_[k].next) continue;
    const int n = timers_[k].intno;
    if (timers_[k].single) {
      timers_.erase(timers_.begin() + static_cast<long>(k));
      --k;
    } else {
      // A late timer fires once, not once per missed period (the IRC5 does not queue them).
      while (timers_[k].next <= time_ + 1e-9) timers_[k].next += timers_[k].period;
    }
    trap(n);
  }
}

bool RapidTask::interruptStatement(const std::string& n, const Statement& s) {
  auto positional = [&](std::size_t i) -> const Expr& {
    std::size_t k = 0;
    for (const auto& a : s.args)
      if (a.name.empty() && k++ == i) return *a.value;
    throw RapidError("", s.line, "missing argument");
  };
  auto has = [&](const char* name) {
    for (const auto& a : s.args)
      if (lower(a.name) == name) return true;
    return false;
  };
  auto intnumVar = [&](const Expr& e) -> Value* {
    Value* v = lookup(e.name);
    if (!v) throw RapidError("", s.line, "unknown data '" + e.name + "'");
    return v;
  };
  auto connectedNumber = [&](const Expr& e) {
    const int no = static_cast<int>(intnumVar(e)->num);
    if (!connected_.count(no)) throw RapidError("", s.line, "41000 interrupt '" + e.name + "' is not connected");
    return no;
  };
  if (n == "connect") {
    Value* v = intnumVar(positional(0));
    if (connected_.count(static_cast<int>(v->num)))
      throw RapidError("", s.line, "41000 interrupt '" + positional(0).name + "' is already connected");
    const std::string trap_name = lower(positional(1).name);
    const std::size_t mod = frames_.back().module;
    const Routine* target = nullptr;
    std::size_t target_mod = mod;
    for (const auto& r : modules_[mod].routines)
      if (r.trap && lower(r.name) == trap_name) target = &r;
    for (std::size_t k = 0; k < modules_.size() && !target; ++k)
      for (const auto& r : modules_[k].routines)
        if (r.trap && !r.local && lower(r.name) == trap_name) {
          target = &r;
          target_mod = k;
        }
    if (!target) throw RapidError("", s.line, "unknown trap routine '" + positional(1).name + "'");
    const int no = next_intno_++;
    *v = Value::ofNum(no);
    connected_[no] = {target_mod, target};
    return true;
  }
  if (n == "idelete") {
    Value* v = intnumVar(positional(0));
    const int no = static_cast<int>(v->num);
    connected_.erase(no);
    timers_.erase(
        std::remove_if(timers_.begin(), timers_.end(), [&](const TimerInterrupt& t) { return t.intno == no; }),
        timers_.end());
    signal_interrupts_.erase(std::remove_if(signal_interrupts_.begin(), signal_interrupts_.end(),
                                            [&](const SignalInterrupt& t) { return t.intno == no; }),
                             signal_interrupts_.end());
    *v = Value::ofNum(0);
    return true;
  }
  if (n == "itimer") {
    const double period = eval(positional(0)).num;
    const bool single = has("single") || has("singlesafe");
    // RAPID reference: at least 0.01 s for a single, 0.1 s for a cyclic timer interrupt.
    if (!std::isfinite(period) || period < (single ? 0.01 : 0.1) - 1e-12)
      throw RapidError("", s.line, std::string("ITimer time must be at least ") + (single ? "0.01" : "0.1") + " s");
    const int no = connectedNumber(positional(1));
    timers_.push_back(TimerInterrupt{no, period, time_ + period, single});
    return true;
  }
  if (n == "isignaldo") {
    const double trigger = eval(positional(1)).num;
    if (trigger != 0 && trigger != 1 && trigger != 2)
      throw RapidError("", s.line, "ISignalDO TriggValue must be 0, 1 or 2 (edge)");
    const int no = connectedNumber(positional(2));
    std::string canonical = positional(0).name;
    for (const auto& [name, v] : outputs_)
      if (lower(name) == lower(canonical)) canonical = name;
    signal_interrupts_.push_back(
        SignalInterrupt{no, canonical, static_cast<int>(trigger), has("single") || has("singlesafe")});
    return true;
  }
  if (n == "stopmove") {
    halted_ = true;  // the emulator stops at once (no ramp down on the path)
    if (!queue_.empty()) queue_.front()->v = 0;
    return true;
  }
  if (n == "startmove") {
    halted_ = false;
    return true;
  }
  if (n == "errwrite") {
    const int type = has("w") ? 2 : has("i") ? 1 : 3;
    std::string reason = eval(positional(1)).str;
    for (const char* rl : {"rl2", "rl3", "rl4"})
      for (const auto& a : s.args)
        if (lower(a.name) == rl) reason += " " + eval(*a.value).str;
    if (on_elog) on_elog(type, eval(positional(0)).str, reason);
    return true;
  }
  return false;
}

}  // namespace rapid
}  // namespace laam
