// Interrupts, TRAPs and event routines of the RAPID interpreter, and the generated interlock run
// on it: the PC heartbeat watchdog switches the laser off within its limit on the controller
// clock once the heartbeat stops (and, with the interlock off, the laser stays on: the IRC5
// keeps its outputs); the event routine switches the outputs off on E-stop and motion errors.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "laam_correction/abb/rapid/rapid_interpreter.hpp"
#include "laam_correction/abb/rapid/rapid_writer.hpp"
#include "test_helpers.hpp"

namespace {

using laam::rapid::RapidError;
using laam::rapid::RapidProgram;
using laam::rapid::RapidTask;

const std::vector<std::string> kSignals = {"doLaserOn", "doScanTrigger", "doPowderOn", "doGasOn", "doLaamHeartbeat"};

using laam_test::longTrack;  // test_helpers.hpp: 60 mm at 3 mm/s, laser on

struct TaskRun {
  std::unique_ptr<RapidTask> task;
  std::vector<laam::rapid::IoEvent> io;
  std::vector<std::string> errors, elog;
  bool ended = false;
  bool beat_level = false;  // the heartbeat output as the "PC" last set it
  double next_beat = 0.0;   // s, controller clock
};

// Loads the modules into a task with the cell's signals and the event routine registered as
// docs/controller_setup.md tells a site to (unless `register_events` is false).
void setUp(TaskRun& r, const std::vector<laam::RapidModule>& modules, bool register_events = true) {
  RapidProgram program(kSignals);
  for (const auto& m : modules) program.loadModule(m.text, m.name + ".mod", false);
  r.task = std::make_unique<RapidTask>(laam::rapid::MotionConfig{}, kSignals);
  if (register_events)
    for (const char* e : {"STOP", "QSTOP", "RESTART", "RESET"}) r.task->setEventRoutine(e, "laamOutputsOff");
  r.task->on_io = [&r](const laam::rapid::IoEvent& e) { r.io.push_back(e); };
  r.task->on_error = [&r](int, const std::string&, const std::string& reason) { r.errors.push_back(reason); };
  r.task->on_elog = [&r](int, const std::string& title, const std::string&) { r.elog.push_back(title); };
  r.task->on_program_end = [&r] { r.ended = true; };
  r.task->resetProgramPointer(program);
  r.task->start();
}

// Steps the controller clock (4 ms cycles) to `until`, toggling the heartbeat every
// `heartbeat_period` s while the clock is before `heartbeat_until`.
void runUntil(TaskRun& r, double until, double heartbeat_until, double heartbeat_period = 0.1) {
  while (r.task->time() < until - 1e-9) {
    if (r.task->time() < heartbeat_until && r.task->time() + 1e-9 >= r.next_beat) {
      r.beat_level = !r.beat_level;
      r.task->setOutput("doLaamHeartbeat", r.beat_level ? 1 : 0);
      r.next_beat = r.task->time() + heartbeat_period;
    }
    r.task->step(0.004);
  }
}

std::string describe(const TaskRun& r) {
  std::string d = "t=" + std::to_string(r.task->time()) + " ended=" + std::to_string(r.ended) +
                  " running=" + std::to_string(r.task->state() == RapidTask::State::Running) + " line " +
                  std::to_string(r.task->pointerLine()) + " tcp " +
                  std::to_string(r.task->tcpInWobj().translation().x()) + " " +
                  std::to_string(r.task->tcpInWobj().translation().z()) + " elog:";
  for (const auto& e : r.elog) d += " [" + e + "]";
  for (const auto& e : r.errors) d += " error [" + e + "]";
  int beats = 0;
  for (const auto& e : r.io) beats += e.signal == "doLaamHeartbeat";
  return d + " heartbeat events " + std::to_string(beats);
}

// Runs with a live heartbeat until the laser is on (bounded: 60 s of controller time, the
// approach from the initial joints takes ~16 s), then 2 s more; returns the laser-on time.
double runToTrack(TaskRun& r) {
  while (r.task->output("doLaserOn") != 1 && r.task->time() < 60.0 && r.task->state() == RapidTask::State::Running)
    runUntil(r, r.task->time() + 0.1, 1e9);
  const double t_on = r.task->time();
  runUntil(r, t_on + 2.0, 1e9);
  return t_on;
}

double lastEvent(const TaskRun& r, const std::string& signal, int value) {
  double t = -1;
  for (const auto& e : r.io)
    if (e.signal == signal && e.value == value) t = e.time;
  return t;
}

TEST(RapidInterlock, HeartbeatLostSwitchesTheLaserOffWithinTheLimit) {
  TaskRun r;
  setUp(r, laam::generateRapidPrintProgram(longTrack()));
  // The PC is alive: the laser goes on and stays on (no false trip).
  runToTrack(r);
  ASSERT_TRUE(r.errors.empty()) << r.errors.front();
  ASSERT_EQ(r.task->output("doLaserOn"), 1) << describe(r);
  ASSERT_EQ(r.task->state(), RapidTask::State::Running);
  const double last_beat = lastEvent(r, "doLaamHeartbeat", 0) > lastEvent(r, "doLaamHeartbeat", 1)
                               ? lastEvent(r, "doLaamHeartbeat", 0)
                               : lastEvent(r, "doLaamHeartbeat", 1);
  // The PC is gone: no more toggles.
  runUntil(r, r.task->time() + 2.0, 0.0);
  const double off = lastEvent(r, "doLaserOn", 0);
  ASSERT_GT(off, last_beat);
  EXPECT_LE(off - last_beat, 0.5 + 1e-9);   // RapidCommonOptions::heartbeat_limit
  EXPECT_GE(off - last_beat, 0.4 - 0.004);  // not before limit - check period
  EXPECT_EQ(r.task->output("doLaserOn"), 0);
  EXPECT_EQ(r.task->output("doScanTrigger"), 0);
  EXPECT_EQ(r.task->state(), RapidTask::State::Stopped);
  EXPECT_TRUE(r.ended);                       // EXIT: the program ended
  EXPECT_FALSE(r.task->hasProgramPointer());  // restart from main only
  ASSERT_FALSE(r.elog.empty());
  EXPECT_EQ(r.elog.front(), "LAAM PC heartbeat lost");
  // The robot stood still from the trip on.
  const Eigen::Vector3d at_trip = r.task->tcpInWobj().translation();
  runUntil(r, r.task->time() + 1.0, 0.0);
  EXPECT_LT((r.task->tcpInWobj().translation() - at_trip).norm(), 1e-9);
}

TEST(RapidInterlock, WithoutTheInterlockTheLaserStaysOn) {
  TaskRun r;
  laam::RapidPrintOptions o;
  o.interlock = false;
  setUp(r, laam::generateRapidPrintProgram(longTrack(), o));
  runToTrack(r);
  runUntil(r, r.task->time() + 5.0, 0.0);  // no heartbeat
  EXPECT_EQ(r.task->output("doLaserOn"), 1) << describe(r);
  EXPECT_EQ(r.task->state(), RapidTask::State::Running);
}

TEST(RapidInterlock, EmergencyStopRunsTheQstopEventRoutine) {
  for (bool registered : {true, false}) {
    TaskRun r;
    setUp(r, laam::generateRapidPrintProgram(longTrack()), registered);
    runToTrack(r);
    ASSERT_EQ(r.task->output("doLaserOn"), 1) << describe(r);
    r.task->emergencyStop();
    // Registered: laamOutputsOff ran. Not registered: the IRC5 keeps the output as it was.
    EXPECT_EQ(r.task->output("doLaserOn"), registered ? 0 : 1) << "registered " << registered;
  }
}

TEST(RapidInterlock, MotionErrorRunsTheStopEventRoutine) {
  for (bool registered : {true, false}) {
    TaskRun r;
    setUp(r, laam::generateRapidPrintProgram(longTrack()), registered);
    runToTrack(r);
    ASSERT_EQ(r.task->output("doLaserOn"), 1) << describe(r);
    r.task->raiseError("50204 Motion supervision");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.task->state(), RapidTask::State::Stopped);
    EXPECT_EQ(r.task->output("doLaserOn"), registered ? 0 : 1) << "registered " << registered;
  }
}

TEST(RapidInterlock, OutputsOffOnStopIsAnExplicitOption) {
  TaskRun r;
  laam::RapidPrintOptions o;
  o.interlock = false;
  setUp(r, laam::generateRapidPrintProgram(longTrack(), o), false);
  runToTrack(r);
  ASSERT_EQ(r.task->output("doLaserOn"), 1) << describe(r);
  r.task->stop();
  runUntil(r, r.task->time() + 2.0, 0.0);
  ASSERT_EQ(r.task->state(), RapidTask::State::Stopped);
  EXPECT_EQ(r.task->output("doLaserOn"), 1);  // an IRC5 keeps it
  r.task->setOutputsOffOnStop(true);
  r.task->start();
  runUntil(r, r.task->time() + 0.5, 0.0);
  r.task->stop();
  runUntil(r, r.task->time() + 2.0, 0.0);
  EXPECT_EQ(r.task->output("doLaserOn"), 0);
}

std::string module(const std::string& decls, const std::string& main_body, const std::string& routines) {
  return "MODULE M\n" + decls + "  PROC main()\n" + main_body + "  ENDPROC\n" + routines + "ENDMODULE\n";
}

TEST(RapidInterrupts, TimerAndSignalTrapsRunOnTheControllerClock) {
  // The program reports its TRAP counts through two outputs at the end: 9-10 timer interrupts
  // in the first second (period 0.1 s), none after IDelete, and one rising edge of doGasOn.
  RapidProgram program(kSignals);
  program.loadModule(module("  VAR intnum irT;\n  VAR intnum irS;\n  VAR num nT:=0;\n  VAR num nS:=0;\n",
                            "    CONNECT irT WITH trT;\n    ITimer 0.1, irT;\n"
                            "    CONNECT irS WITH trS;\n    ISignalDO doGasOn, 1, irS;\n"
                            "    WaitTime 1.0;\n    IDelete irT;\n    WaitTime 1.0;\n"
                            "    IF nT >= 9 AND nT <= 10 THEN\n      SetDO doPowderOn, 1;\n    ENDIF\n"
                            "    IF nS = 1 THEN\n      SetDO doScanTrigger, 1;\n    ENDIF\n",
                            "  TRAP trT\n    nT:=nT + 1;\n  ENDTRAP\n"
                            "  TRAP trS\n    nS:=nS + 1;\n  ENDTRAP\n"),
                     "", false);
  RapidTask task(laam::rapid::MotionConfig{}, kSignals);
  task.resetProgramPointer(program);
  task.start();
  for (int i = 0; i < 100; ++i) task.step(0.004);  // 0.4 s
  task.setOutput("doGasOn", 1);                    // rising edge: trS
  task.step(0.004);
  task.setOutput("doGasOn", 0);  // falling edge: not for TriggValue 1
  for (int i = 0; i < 1000 && task.state() == RapidTask::State::Running; ++i) task.step(0.004);
  EXPECT_EQ(task.state(), RapidTask::State::Stopped);
  EXPECT_EQ(task.output("doPowderOn"), 1);
  EXPECT_EQ(task.output("doScanTrigger"), 1);
}

TEST(RapidInterrupts, RefusedAsAnIrc5RefusesThem) {
  RapidProgram p(kSignals);
  // A TRAP is not callable.
  EXPECT_THROW(p.loadModule(module("", "    trX;\n", "  TRAP trX\n  ENDTRAP\n"), "", false), RapidError);
  // CONNECT needs a TRAP, not a PROC.
  EXPECT_THROW(
      p.loadModule(module("  VAR intnum ir;\n", "    CONNECT ir WITH pX;\n", "  PROC pX()\n  ENDPROC\n"), "", false),
      RapidError);
  // intnum is VAR without a value.
  EXPECT_THROW(p.loadModule(module("  CONST intnum ir:=1;\n", "", ""), "", false), RapidError);
  // Cyclic ITimer below 0.1 s: an execution error.
  RapidProgram q(kSignals);
  q.loadModule(module("  VAR intnum ir;\n", "    CONNECT ir WITH trX;\n    ITimer 0.05, ir;\n    WaitTime 1;\n",
                      "  TRAP trX\n  ENDTRAP\n"),
               "", false);
  RapidTask task(laam::rapid::MotionConfig{}, kSignals);
  std::string error;
  task.on_error = [&](int, const std::string&, const std::string& reason) { error = reason; };
  task.resetProgramPointer(q);
  task.start();
  task.step(0.1);
  EXPECT_NE(error.find("ITimer"), std::string::npos) << error;
  // A motion instruction in a TRAP is refused at run time.
  RapidProgram m(kSignals);
  m.loadModule(module("  VAR intnum ir;\n  CONST jointtarget j:=[[0,0,0,0,30,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\n",
                      "    CONNECT ir WITH trX;\n    ITimer \\Single, 0.05, ir;\n    WaitTime 1;\n",
                      "  TRAP trX\n    MoveAbsJ j, v100, fine, tool0;\n  ENDTRAP\n"),
               "", false);
  RapidTask t2(laam::rapid::MotionConfig{}, kSignals);
  error.clear();
  t2.on_error = [&](int, const std::string&, const std::string& reason) { error = reason; };
  t2.resetProgramPointer(m);
  t2.start();
  t2.step(0.2);
  EXPECT_NE(error.find("not allowed in a TRAP"), std::string::npos) << error;
}

}  // namespace
