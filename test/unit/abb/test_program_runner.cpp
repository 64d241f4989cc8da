// laam::ProgramRunner against the scripted fake IRC5 (test/support/fake_abb_controller.hpp) in
// this process, through a real RwsClient and EGM over loopback: a program to its end, a program
// the controller stops with an error, cancel = stop + laser off, a lost HTTP connection and a
// lost EGM stream (both end with the laser off), rejections that never reach the controller.
// The runner's header (Eigen) before httplib.h: glibc's resolver macros break Eigen otherwise.
#include "laam_correction/abb/program_runner.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <functional>
#include <mutex>

#include "fake_abb_controller.hpp"
#include "laam_correction/abb/rws_client.hpp"

namespace {

using laam_test::FakeAbbController;

// Everything the runner reported, with waits on it.
struct Recorder {
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<std::pair<laam::ProgramJob, laam::ProgramOutcome>> done;
  std::vector<std::string> dropped;
  std::vector<std::string> feedback;
  std::vector<std::string> log;

  laam::ProgramRunnerCallbacks callbacks() {
    laam::ProgramRunnerCallbacks cb;
    cb.log = [this](laam::RunnerLogLevel, const std::string& text, bool) { add(log, text); };
    cb.feedback = [this](std::uint64_t, const std::string& state, const std::string&, double) { add(feedback, state); };
    cb.job_done = [this](const laam::ProgramJob& job, const laam::ProgramOutcome& outcome) {
      std::lock_guard<std::mutex> lock(mutex);
      done.emplace_back(job, outcome);
      cv.notify_all();
    };
    cb.job_dropped = [this](const laam::ProgramJob&, const std::string& message, bool) { add(dropped, message); };
    return cb;
  }
  void add(std::vector<std::string>& list, const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex);
    list.push_back(text);
    cv.notify_all();
  }
  // Waits (wall clock) for the first outcome; nullopt on timeout.
  std::optional<laam::ProgramOutcome> outcome(double seconds) {
    std::unique_lock<std::mutex> lock(mutex);
    if (!cv.wait_for(lock, std::chrono::duration<double>(seconds), [&] { return !done.empty(); })) return std::nullopt;
    return done.front().second;
  }
  bool saw(const std::vector<std::string>& list, const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& t : list)
      if (t.find(text) != std::string::npos) return true;
    return false;
  }
};

bool waitFor(const std::function<bool()>& condition, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return condition();
}

// A 20 mm square at z = 1 mm, two laser tracks (as the rostests' square).
laam::ToolPath square(double side = 0.02) {
  laam::ToolPath p;
  const double c[5][2] = {{0, 0}, {side, 0}, {side, side}, {0, side}, {0, 0}};
  for (int i = 0; i < 4; ++i) {
    laam::ToolSegment s;
    s.start = laam::Point3(c[i][0], c[i][1], 0.001);
    s.end = laam::Point3(c[i + 1][0], c[i + 1][1], 0.001);
    s.laser_on = i != 2;
    s.speed = s.laser_on ? 0.02 : 0.05;
    p.segments.push_back(s);
  }
  return p;
}

// The fake IRC5, an RwsClient to it and a runner with the rostest's settings, EGM streaming.
class ProgramRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fake_ = std::make_unique<FakeAbbController>(0.5);
    laam::RwsOptions ro;
    ro.port = fake_->rwsPort();
    ro.connect_timeout = 0.5;
    ro.request_timeout = 0.5;
    rws_ = std::make_unique<laam::RwsClient>(ro);
    laam::ProgramRunnerOptions o;
    o.egm_port = 0;
    o.egm_bind_address = "127.0.0.1";
    o.egm_timeout = 0.3;
    o.status_period = 0.2;
    o.request_timeout = ro.request_timeout;
    o.limits.envelope_min = laam::Point3(-0.25, -0.25, -0.01);
    o.limits.envelope_max = laam::Point3(0.25, 0.25, 0.30);
    runner_ = std::make_unique<laam::ProgramRunner>(*rws_, o, rec_.callbacks());
    runner_->start();
    fake_->startEgm(runner_->egmPort());
    ASSERT_TRUE(waitFor([&] { return runner_->status().egm_ok; }, 3.0)) << "no EGM stream";
  }
  void TearDown() override {
    runner_.reset();
    rws_.reset();
    fake_.reset();
  }
  // Prepares and enqueues the square as goal `goal`.
  void runSquare(std::uint64_t goal = 1) {
    laam::ProgramJob job;
    ASSERT_EQ(runner_->prepare(square(), "nominal", "workpiece", &job), "");
    job.goal = goal;
    ASSERT_EQ(runner_->enqueue(std::move(job)), "");
  }

  Recorder rec_;
  std::unique_ptr<FakeAbbController> fake_;
  std::unique_ptr<laam::RwsClient> rws_;
  std::unique_ptr<laam::ProgramRunner> runner_;
};

TEST_F(ProgramRunnerTest, SquareRunsToTheEndWithLaserOffConfirmed) {
  runSquare();
  const auto outcome = rec_.outcome(10.0);
  ASSERT_TRUE(outcome);
  EXPECT_EQ(outcome->text, "program LAAM_PRINT finished, laser off confirmed");
  EXPECT_TRUE(outcome->finished);
  EXPECT_TRUE(outcome->laser_off);
  EXPECT_FALSE(outcome->error);
  EXPECT_FALSE(outcome->cancelled);
  EXPECT_GT(outcome->duration, 0.4);
  EXPECT_EQ(fake_->starts(), 1);
  EXPECT_FALSE(fake_->laserOn());
  EXPECT_TRUE(fake_->loadedModules().empty()) << "modules unloaded after the run";
  EXPECT_EQ(fake_->files().count("LAAM_PRINT.mod"), 1u);
  EXPECT_TRUE(rec_.saw(rec_.feedback, "uploading"));
  EXPECT_TRUE(rec_.saw(rec_.feedback, "running"));
  EXPECT_TRUE(rec_.saw(rec_.log, "running LAAM_PRINT"));
  const laam::RobotStatus s = runner_->status();
  EXPECT_EQ(s.last_event, outcome->text);
  EXPECT_EQ(s.program, "LAAM_PRINT");
  EXPECT_FALSE(s.laser_on);
  EXPECT_TRUE(s.rws_ok);
}

// Whoever switched it on: the idle bridge switches the laser off and says so.
TEST_F(ProgramRunnerTest, LaserFoundOnWhileIdleIsSwitchedOff) {
  fake_->setSignal("doLaserOn", true);
  ASSERT_TRUE(waitFor([&] { return !fake_->laserOn(); }, 5.0)) << "the idle bridge left the laser on";
  ASSERT_TRUE(waitFor([&] { return rec_.saw(rec_.log, "found on while idle"); }, 2.0));
}

// The interlock's heartbeat is toggled while a program runs, and not while idle.
TEST_F(ProgramRunnerTest, HeartbeatIsToggledWhileAProgramRuns) {
  EXPECT_EQ(fake_->signalWrites("doLaamHeartbeat"), 0);
  laam::ProgramJob job;
  ASSERT_EQ(runner_->prepare(square(), "nominal", "workpiece", &job), "");
  ASSERT_EQ(runner_->enqueue(std::move(job)), "");
  ASSERT_TRUE(rec_.outcome(10.0));
  const int writes = fake_->signalWrites("doLaamHeartbeat");
  EXPECT_GE(writes, 3);  // the fake's program runs for ~0.5 s, polled every 20 ms
  std::this_thread::sleep_for(std::chrono::milliseconds(600));  // 3 idle status polls
  EXPECT_EQ(fake_->signalWrites("doLaamHeartbeat"), writes);
}

TEST_F(ProgramRunnerTest, ProgramErrorIsTheControllersReason) {
  fake_->failNextProgram("Execution error");
  runSquare();
  const auto outcome = rec_.outcome(10.0);
  ASSERT_TRUE(outcome);
  EXPECT_EQ(outcome->text,
            "program LAAM_PRINT stopped by the controller: Execution error - line 12, laser off confirmed");
  EXPECT_FALSE(outcome->finished);
  EXPECT_TRUE(outcome->error);
  EXPECT_TRUE(outcome->laser_off);
  EXPECT_FALSE(fake_->laserOn());
}

TEST_F(ProgramRunnerTest, CancelStopsTheProgramWithLaserOffConfirmed) {
  rws_->request("POST", "/fake/run_time?seconds=60", {}, {200, 204});
  runSquare(7);
  ASSERT_TRUE(waitFor([&] { return fake_->running() && fake_->laserOn(); }, 5.0));
  runner_->cancel(7);
  const auto outcome = rec_.outcome(10.0);
  ASSERT_TRUE(outcome);
  EXPECT_EQ(outcome->text, "stop requested: program stopped, laser off confirmed");
  EXPECT_TRUE(outcome->cancelled);
  EXPECT_TRUE(outcome->laser_off);
  EXPECT_FALSE(outcome->finished);
  EXPECT_FALSE(fake_->running());
  EXPECT_FALSE(fake_->laserOn());
  EXPECT_GE(fake_->stops(), 1);
  EXPECT_TRUE(rec_.saw(rec_.feedback, "stopping"));
}

TEST_F(ProgramRunnerTest, StopServiceWaitsForTheStopAndConfirmsLaserOff) {
  rws_->request("POST", "/fake/run_time?seconds=60", {}, {200, 204});
  runSquare();
  ASSERT_TRUE(waitFor([&] { return fake_->running(); }, 5.0));
  std::string message;
  EXPECT_TRUE(runner_->stop(&message));
  EXPECT_EQ(message, "stop requested: program stopped, laser off confirmed");
  EXPECT_FALSE(fake_->laserOn());
  ASSERT_TRUE(rec_.outcome(5.0));
  EXPECT_FALSE(rec_.outcome(0.0)->cancelled) << "a ~stop is not a cancel";
  // Idle: only the laser off.
  EXPECT_TRUE(runner_->stop(&message));
  EXPECT_EQ(message, "no program running; laser output off");
}

TEST_F(ProgramRunnerTest, LostHttpConnectionEndsWithLaserOff) {
  rws_->request("POST", "/fake/run_time?seconds=60", {}, {200, 204});
  runSquare();
  ASSERT_TRUE(waitFor([&] { return fake_->running() && fake_->laserOn(); }, 5.0));
  fake_->blackHole(1.5);
  const auto outcome = rec_.outcome(15.0);
  ASSERT_TRUE(outcome);
  EXPECT_EQ(outcome->text.rfind("HTTP connection lost", 0), 0u) << outcome->text;
  EXPECT_NE(outcome->text.find("program stopped, laser off confirmed"), std::string::npos) << outcome->text;
  EXPECT_TRUE(outcome->error);
  EXPECT_TRUE(outcome->laser_off);
  EXPECT_FALSE(fake_->laserOn());
  EXPECT_FALSE(fake_->running());
}

TEST_F(ProgramRunnerTest, LostEgmStreamEndsWithLaserOff) {
  rws_->request("POST", "/fake/run_time?seconds=60", {}, {200, 204});
  runSquare();
  ASSERT_TRUE(waitFor([&] { return fake_->running() && fake_->laserOn(); }, 5.0));
  fake_->pauseEgm(true);
  const auto outcome = rec_.outcome(10.0);
  ASSERT_TRUE(outcome);
  EXPECT_EQ(outcome->text.rfind("EGM stream lost (no EgmRobot for 0.300000 s)", 0), 0u) << outcome->text;
  EXPECT_NE(outcome->text.find("program stopped, laser off confirmed"), std::string::npos) << outcome->text;
  EXPECT_TRUE(outcome->laser_off);
  EXPECT_FALSE(fake_->laserOn());
  EXPECT_TRUE(rec_.saw(rec_.log, "EGM stream lost (no EgmRobot for 0.300 s)"));
  EXPECT_FALSE(runner_->status().egm_ok);
}

TEST_F(ProgramRunnerTest, SecondJobWhileBusyIsRefusedAndRejectionsSendNothing) {
  rws_->request("POST", "/fake/run_time?seconds=60", {}, {200, 204});
  runSquare();
  ASSERT_TRUE(waitFor([&] { return fake_->running(); }, 5.0));
  laam::ProgramJob second;
  ASSERT_EQ(runner_->prepare(square(), "correction", "", &second), "");
  EXPECT_EQ(runner_->enqueue(std::move(second)), "LAAM_PRINT");
  std::string message;
  runner_->stop(&message);
  ASSERT_TRUE(rec_.outcome(10.0));

  const std::size_t requests = fake_->server().served().size();
  laam::ProgramJob job;
  EXPECT_EQ(runner_->prepare(square(), "nominal", "world", &job), "frame 'world' is not 'workpiece'");
  EXPECT_EQ(runner_->prepare(square(), "spiral", "workpiece", &job), "kind must be nominal, correction or scan");
  EXPECT_NE(runner_->prepare(square(1.0), "nominal", "workpiece", &job).find("outside the work envelope"),
            std::string::npos);
  EXPECT_EQ(fake_->server().served().size(), requests) << "validation never talks to the controller";
  EXPECT_EQ(fake_->starts(), 1);
}

TEST_F(ProgramRunnerTest, ShutdownStopsTheRunningProgramWithLaserOff) {
  rws_->request("POST", "/fake/run_time?seconds=60", {}, {200, 204});
  runSquare();
  ASSERT_TRUE(waitFor([&] { return fake_->running() && fake_->laserOn(); }, 5.0));
  runner_->shutdown();  // as the nodelet's destructor: the running program stops, laser off
  EXPECT_TRUE(runner_->shuttingDown());
  ASSERT_TRUE(rec_.outcome(0.0));
  EXPECT_EQ(rec_.outcome(0.0)->text, "ROS shutdown: program stopped, laser off confirmed");
  EXPECT_FALSE(fake_->laserOn());
  EXPECT_FALSE(fake_->running());
}

}  // namespace
