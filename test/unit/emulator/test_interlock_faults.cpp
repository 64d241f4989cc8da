// Fault injection against the controller emulator with the bridge's own program runner over RWS
// (docs/reliability.md, "Controller interlock and bridge"):
//  - SIGKILL of the process that runs the bridge mid-track: the generated program's heartbeat
//    watchdog switches doLaserOn off within heartbeat_limit on the controller clock; with the
//    interlock disabled it stays on (the IRC5 keeps its outputs; nothing else switches it off);
//  - emergency stop and motion error mid-track: the event routine switches it off at once.
// The bridge runs in a forked child (forked before any thread exists, so the child is a clean
// single-threaded process), the emulator in this process. Every wait is bounded; the times
// asserted are controller-clock times from the emulator's own output log.
#include "laam_correction/emulator/controller_emulator.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>

#include "laam_correction/abb/program_runner.hpp"
#include "laam_correction/abb/rws_client.hpp"
#include "test_helpers.hpp"

namespace {

using laam::emu::ControllerEmulator;
using laam::emu::EmulatorOptions;

// Controller seconds per wall second (the approach from the initial joints takes ~16 s of
// controller time) and heartbeat_limit as the launch files set it in simulation, 0.5 s of wall
// time (docs/controller_setup.md): the bridge here shares two loaded cores with the emulator.
constexpr double kTimeScale = 5.0;
constexpr double kLimit = 0.5 * kTimeScale;  // s, controller clock

using laam_test::longTrack;  // test_helpers.hpp: 60 mm at 3 mm/s, laser on

// A UDP port the OS has free now, for the EGM stream (the runner binds it again at once).
int freeUdpPort() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  const bool ok = fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
  if (fd >= 0) ::close(fd);
  return ok ? ntohs(a.sin_port) : 0;
}

laam::ProgramRunnerOptions runnerOptions(bool interlock, int egm_port) {
  laam::ProgramRunnerOptions o;
  o.egm_port = egm_port;  // the runner supervises the EGM stream as in the cell
  o.egm_bind_address = "127.0.0.1";
  o.limits.envelope_min = laam::Point3(-0.25, -0.25, -0.01);
  o.limits.envelope_max = laam::Point3(0.25, 0.25, 0.30);
  o.print_options.interlock = interlock;
  o.print_options.heartbeat_limit = kLimit;
  laam::shareCommonScanOptions(o);
  return o;
}

laam::RwsOptions rwsOptions(int port) {
  laam::RwsOptions r;
  r.port = port;
  r.connect_timeout = 1.0;
  r.request_timeout = 2.0;
  return r;
}

EmulatorOptions emulatorOptions(int egm_port) {
  EmulatorOptions o;
  o.port = 0;
  o.egm_port = egm_port;
  o.egm_rate = 50.0;  // Hz of controller time
  o.time_scale = kTimeScale;
  return o;
}

// Waits (wall clock, bounded) until `done`.
bool waitFor(const std::function<bool()>& done, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return done();
}

// The child: a bridge (RwsClient + ProgramRunner) that runs the track and then just lives on.
[[noreturn]] void bridgeChild(int port_pipe, bool interlock, int egm_port) {
  int port = 0;
  if (::read(port_pipe, &port, sizeof port) != static_cast<ssize_t>(sizeof port)) ::_exit(3);
  laam::RwsClient rws(rwsOptions(port));
  laam::ProgramRunner runner(rws, runnerOptions(interlock, egm_port), {});
  runner.start();
  for (int i = 0; i < 1000 && !runner.status().egm_ok; ++i) ::usleep(10000);
  laam::ProgramJob job;
  if (!runner.prepare(longTrack(), "nominal", "workpiece", &job).empty()) ::_exit(4);
  if (!runner.enqueue(std::move(job)).empty()) ::_exit(5);
  for (;;) ::pause();  // until SIGKILL
}

struct KillResult {
  double kill_time = -1;  // controller clock when SIGKILL was sent
  double last_beat = -1;  // controller time of the last heartbeat edge before the kill
  double laser_off = -1;  // controller time of the first doLaserOn 0 after the kill, -1: none
  int laser_after = -1;   // doLaserOn at kill_time + kLimit + 1 s
  bool program_running_after = false;
  bool heartbeat_lost_logged = false;
};

KillResult killBridgeMidTrack(bool interlock) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  const int egm_port = freeUdpPort();
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(fds[1]);
    bridgeChild(fds[0], interlock, egm_port);
  }
  ::close(fds[0]);
  KillResult r;
  ControllerEmulator emu(emulatorOptions(egm_port));
  const int port = emu.start();
  EXPECT_EQ(::write(fds[1], &port, sizeof port), static_cast<ssize_t>(sizeof port));
  ::close(fds[1]);
  // The laser on, then one more controller second of the track: the bridge is mid-track.
  const bool on = waitFor([&] { return emu.output("doLaserOn") == 1; }, 60.0);
  EXPECT_TRUE(on) << "the track never started";
  double t_on = emu.controllerTime();
  waitFor([&] { return emu.controllerTime() > t_on + 2.0; }, 10.0);
  EXPECT_EQ(emu.output("doLaserOn"), 1) << "laser off before the kill (false trip of the watchdog?)";
  ::kill(child, SIGKILL);
  r.kill_time = emu.controllerTime();
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));
  waitFor([&] { return emu.controllerTime() > r.kill_time + kLimit + 1.0; }, 30.0);
  r.laser_after = emu.output("doLaserOn");
  for (const auto& e : emu.ioEvents()) {
    if (e.signal == "doLaamHeartbeat" && e.time <= r.kill_time) r.last_beat = e.time;
    if (e.signal == "doLaserOn" && e.value == 0 && e.time > t_on && r.laser_off < 0) r.laser_off = e.time;
  }
  for (const auto& m : emu.eventLog()) r.heartbeat_lost_logged |= m.title == "LAAM PC heartbeat lost";
  // Still running? (the interlock ended the program; without it the track goes on)
  r.program_running_after = !r.heartbeat_lost_logged && r.laser_after == 1;
  emu.stop();
  return r;
}

TEST(InterlockFaults, SigkillOfTheBridgeSwitchesTheLaserOffWithinTheHeartbeatLimit) {
  const KillResult r = killBridgeMidTrack(true);
  std::cout << "SIGKILL at " << r.kill_time << " s, last heartbeat edge " << r.last_beat << " s, laser off "
            << r.laser_off << " s (controller clock): " << r.laser_off - r.kill_time << " s after the kill, limit "
            << kLimit << " s\n";
  ASSERT_GT(r.last_beat, 0.0) << "the bridge never toggled the heartbeat";
  ASSERT_GT(r.laser_off, 0.0) << "the laser was never switched off";
  EXPECT_GE(r.laser_off, r.kill_time - 1e-9);
  // Within the limit of the last heartbeat the controller saw, hence of the kill too.
  EXPECT_LE(r.laser_off - r.last_beat, kLimit + 1e-9);
  EXPECT_LE(r.laser_off - r.kill_time, kLimit + 1e-9);
  EXPECT_EQ(r.laser_after, 0);
  EXPECT_TRUE(r.heartbeat_lost_logged);
}

TEST(InterlockFaults, SigkillWithoutTheInterlockLeavesTheLaserOn) {
  const KillResult r = killBridgeMidTrack(false);
  EXPECT_LT(r.last_beat, 0.0);  // no heartbeat without the interlock
  EXPECT_LT(r.laser_off, 0.0) << "something switched the laser off at " << r.laser_off;
  EXPECT_EQ(r.laser_after, 1);  // the hazard the interlock removes
  EXPECT_TRUE(r.program_running_after);
}

// In-process bridge: the controller stops the program mid-track by itself.
class ControllerStop : public ::testing::Test {
 protected:
  void run(const std::function<void(ControllerEmulator&)>& fault, const std::string& expected_text) {
    const int egm_port = freeUdpPort();
    ControllerEmulator emu(emulatorOptions(egm_port));
    laam::RwsClient rws(rwsOptions(emu.start()));
    std::mutex m;
    std::optional<laam::ProgramOutcome> outcome;
    laam::ProgramRunnerCallbacks cb;
    cb.log = [](laam::RunnerLogLevel, const std::string& text, bool) { std::cerr << "bridge: " << text << "\n"; };
    cb.job_done = [&](const laam::ProgramJob&, const laam::ProgramOutcome& o) {
      std::lock_guard<std::mutex> lock(m);
      outcome = o;
    };
    laam::ProgramRunner runner(rws, runnerOptions(true, egm_port), cb);
    runner.start();
    ASSERT_TRUE(waitFor([&] { return runner.status().egm_ok; }, 10.0)) << "no EGM stream";
    laam::ProgramJob job;
    ASSERT_EQ(runner.prepare(longTrack(), "nominal", "workpiece", &job), "");
    ASSERT_EQ(runner.enqueue(std::move(job)), "");
    ASSERT_TRUE(waitFor([&] { return emu.output("doLaserOn") == 1; }, 60.0)) << "the track never started";
    const double t_on = emu.controllerTime();
    waitFor([&] { return emu.controllerTime() > t_on + 2.0; }, 10.0);
    ASSERT_EQ(emu.output("doLaserOn"), 1);
    fault(emu);
    const double t_fault = emu.controllerTime();
    // The event routine ran with the fault, in the same controller cycle.
    double off = -1;
    for (const auto& e : emu.ioEvents())
      if (e.signal == "doLaserOn" && e.value == 0 && e.time > t_on && off < 0) off = e.time;
    EXPECT_GE(off, 0.0) << "laser not switched off by the event routine";
    EXPECT_NEAR(off, t_fault, 0.004 + 1e-9);
    EXPECT_EQ(emu.output("doLaserOn"), 0);
    // The bridge sees the controller's stop and reports it with the laser off confirmed.
    ASSERT_TRUE(waitFor(
        [&] {
          std::lock_guard<std::mutex> lock(m);
          return outcome.has_value();
        },
        30.0));
    EXPECT_TRUE(outcome->error);
    EXPECT_TRUE(outcome->laser_off);
    EXPECT_NE(outcome->text.find(expected_text), std::string::npos) << outcome->text;
    runner.shutdown();
  }
};

TEST_F(ControllerStop, EmergencyStopMidTrackRunsQstopAndTheLaserGoesOff) {
  run([](ControllerEmulator& e) { e.emergencyStop(); }, "stopped by the controller");
}

TEST_F(ControllerStop, MotionErrorMidTrackRunsStopAndTheLaserGoesOff) {
  run([](ControllerEmulator& e) { e.motionError(); }, "Motion supervision");
}

}  // namespace
