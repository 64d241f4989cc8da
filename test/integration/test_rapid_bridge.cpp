// RapidBridge end to end (rostest): the nodelet in a manager, a controller on loopback speaking
// RWS 1.0 + EGM (test/integration/rapid_bridge.test). The test watches the bridge's topics and asks the
// controller itself (RWS, plus the fake's /fake/status) whether the laser is off after each fault.
#include <gtest/gtest.h>
#include <nodelet/NodeletUnload.h>
#include <std_srvs/Trigger.h>

#include <cmath>

#include "bridge_test_client.hpp"

using laam_test::Bridge;

namespace {

Bridge* g_bridge = nullptr;

// Starts the square with a long-running program and waits until it runs with the laser on.
void startLongProgram(Bridge& b) {
  b.fakeControl("/fake/run_time?seconds=60");
  b.clearEvents();
  b.send(Bridge::square());
  ASSERT_TRUE(b.waitFor([&] { return b.sawEvent("running LAAM_PRINT"); }, 10.0)) << b.lastEvent();
  ASSERT_TRUE(b.waitFor([&] { return b.fake()["laser"].get<bool>(); }, 5.0));
  ASSERT_TRUE(b.fake()["running"].get<bool>());
}

void expectLaserOffAndStopped(Bridge& b) {
  const auto status = b.fake();
  EXPECT_FALSE(status["laser"].get<bool>());
  EXPECT_FALSE(status["running"].get<bool>());
  EXPECT_GE(status["stops"].get<int>(), 1);
  EXPECT_TRUE(status["loaded"].empty());             // unloaded afterwards
  EXPECT_FALSE(b.rws().digitalSignal("doLaserOn"));  // as RWS reports it
}

}  // namespace

TEST(RapidBridge, StreamsJointStatesAndClockFromEgm) {
  Bridge& b = *g_bridge;
  ASSERT_TRUE(b.waitFor([&] { return b.joints() && b.clock() && b.state() && b.state()->egm_ok; }, 60.0));
  const auto js = b.joints();
  ASSERT_EQ(js->name.size(), 8u);
  EXPECT_EQ(js->name[0], "joint_1");
  EXPECT_EQ(js->name[6], "positioner_joint_1");
  EXPECT_EQ(js->name[7], "positioner_joint_2");
  ASSERT_EQ(js->position.size(), 8u);
  EXPECT_NEAR(js->position[0], 30.0 * M_PI / 180.0, 1e-9);  // EGM degrees -> radians
  EXPECT_NEAR(js->position[2], 10.0 * M_PI / 180.0, 1e-9);
  EXPECT_NEAR(js->position[6], -M_PI / 2, 1e-9);
  EXPECT_NEAR(js->position[7], M_PI, 1e-9);
  // Stamped with the controller clock (starts at 5000 s), which also drives /clock.
  EXPECT_GE(js->header.stamp.toSec(), 5000.0);
  EXPECT_LT(js->header.stamp.toSec(), 5200.0);
  EXPECT_GE(b.clock()->clock.toSec(), 5000.0);
  ASSERT_TRUE(b.waitFor([&] { return b.state()->rws_ok && b.state()->controller_state == "motoron"; }, 5.0));
  EXPECT_EQ(b.state()->operation_mode, "AUTO");
}

TEST(RapidBridge, RunsSquareProgramToTheEnd) {
  Bridge& b = *g_bridge;
  b.fakeControl("/fake/run_time?seconds=0.8");
  b.clearEvents();
  b.send(Bridge::square());
  ASSERT_TRUE(b.waitFor([&] { return b.sawEvent("program LAAM_PRINT finished"); }, 15.0)) << b.lastEvent();
  EXPECT_TRUE(b.sawEvent("laser off confirmed"));
  const auto status = b.fake();
  EXPECT_FALSE(status["laser"].get<bool>());
  EXPECT_FALSE(status["running"].get<bool>());
  EXPECT_TRUE(status["loaded"].empty());
  // The RWS sequence: upload, mastership, loadmod, resetpp, start, ..., unloadmod.
  std::vector<std::string> requests = status["requests"].get<std::vector<std::string>>();
  auto index = [&](const std::string& r) {
    const auto it = std::find(requests.begin(), requests.end(), r);
    return it == requests.end() ? -1 : static_cast<int>(it - requests.begin());
  };
  const int put = index("PUT /fileservice/$HOME/LAAM_PRINT.mod");
  const int load = index("POST /rw/rapid/tasks/T_ROB1?action=loadmod");
  const int reset = index("POST /rw/rapid/execution?action=resetpp");
  const int start = index("POST /rw/rapid/execution?action=start");
  const int unload = index("POST /rw/rapid/tasks/T_ROB1?action=unloadmod");
  ASSERT_GE(put, 0);
  EXPECT_LT(put, load);
  EXPECT_LT(load, reset);
  EXPECT_LT(reset, start);
  EXPECT_LT(start, unload);
  EXPECT_EQ(b.state()->program, "LAAM_PRINT");
}

TEST(RapidBridge, RejectedProgramNeverReachesTheController) {
  Bridge& b = *g_bridge;
  const int starts_before = b.fake()["starts"].get<int>();
  const std::size_t requests_before = b.fake()["requests"].size();
  auto path = Bridge::square();
  path.segments[1].end.x = 0.9;  // far outside the envelope
  path.segments[2].start.x = 0.9;
  b.clearEvents();
  b.send(path);
  ASSERT_TRUE(b.waitFor([&] { return b.sawEvent("rejected"); }, 5.0));
  EXPECT_TRUE(b.sawEvent("outside the work envelope")) << b.lastEvent();
  const auto requests = b.fake()["requests"].get<std::vector<std::string>>();
  for (std::size_t i = requests_before; i < requests.size(); ++i) {  // only status polling since
    EXPECT_EQ(requests[i].find("PUT "), std::string::npos) << requests[i];
    EXPECT_EQ(requests[i].find("action=loadmod"), std::string::npos) << requests[i];
  }
  auto fast = Bridge::square();
  fast.segments[0].speed = 0.5;  // laser-on above the deposition speed limit
  b.clearEvents();
  b.send(fast);
  ASSERT_TRUE(b.waitFor([&] { return b.sawEvent("exceeds the limit"); }, 5.0)) << b.lastEvent();
  EXPECT_EQ(b.fake()["starts"].get<int>(), starts_before);
}

TEST(RapidBridge, StopServiceEndsWithLaserOff) {
  Bridge& b = *g_bridge;
  startLongProgram(b);
  ros::NodeHandle nh;
  std_srvs::Trigger srv;
  ASSERT_TRUE(ros::service::call("/rapid_bridge/stop", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_NE(srv.response.message.find("stop requested: program stopped, laser off confirmed"), std::string::npos)
      << srv.response.message;
  expectLaserOffAndStopped(b);
}

TEST(RapidBridge, LostEgmStreamEndsWithLaserOff) {
  Bridge& b = *g_bridge;
  startLongProgram(b);
  b.fakeControl("/fake/egm?pause=1");
  ASSERT_TRUE(b.waitFor([&] { return b.sawEvent("EGM stream lost"); }, 10.0)) << b.lastEvent();
  ASSERT_TRUE(b.waitFor([&] { return b.sawEvent("laser off confirmed"); }, 10.0)) << b.lastEvent();
  expectLaserOffAndStopped(b);
  EXPECT_FALSE(b.state()->egm_ok);
  // Without a stream the bridge refuses to start anything.
  b.clearEvents();
  b.send(Bridge::square());
  ASSERT_TRUE(b.waitFor([&] { return b.sawEvent("not started: no EGM stream"); }, 5.0)) << b.lastEvent();
  b.fakeControl("/fake/egm?pause=0");
  ASSERT_TRUE(b.waitFor([&] { return b.state()->egm_ok; }, 5.0));
}

TEST(RapidBridge, LostHttpConnectionEndsWithLaserOff) {
  Bridge& b = *g_bridge;
  startLongProgram(b);
  b.fakeControl("/fake/blackhole?seconds=1.5");
  ASSERT_TRUE(b.waitFor([&] { return b.sawEvent("HTTP connection lost"); }, 10.0)) << b.lastEvent();
  ASSERT_TRUE(b.sawEvent("laser off confirmed")) << b.lastEvent();
  expectLaserOffAndStopped(b);
}

// --- ~execute (actionlib): the supervisor's interface ------------------------------------------

using State = actionlib::SimpleClientGoalState;

TEST(RapidBridge, ActionSquareSucceedsWithResultAndFeedback) {
  Bridge& b = *g_bridge;
  laam_test::ExecuteClient exec;
  ASSERT_TRUE(exec.waitForServer(60.0));
  b.fakeControl("/fake/run_time?seconds=0.8");
  const int starts_before = b.fake()["starts"].get<int>();
  exec.send(Bridge::square());
  const State state = exec.waitDone(20.0);
  ASSERT_EQ(state.state_, State::SUCCEEDED) << state.toString() << ": " << state.getText();
  const auto r = exec.result();
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->success);
  EXPECT_TRUE(r->laser_off_confirmed);
  EXPECT_EQ(r->program, "LAAM_PRINT");
  EXPECT_NE(r->message.find("program LAAM_PRINT finished, laser off confirmed"), std::string::npos) << r->message;
  // The modules the controller ran come back for the build record.
  ASSERT_FALSE(r->module_names.empty());
  EXPECT_EQ(r->module_names.front(), "LAAM_PRINT");
  ASSERT_EQ(r->module_texts.size(), r->module_names.size());
  EXPECT_NE(r->module_texts.front().find("MODULE LAAM_PRINT"), std::string::npos)
      << r->module_texts.front().substr(0, 80);
  EXPECT_GT(r->duration, 0.5);  // the fake runs the program for 0.8 s
  EXPECT_LT(r->duration, 15.0);
  EXPECT_EQ(b.fake()["starts"].get<int>(), starts_before + 1);
  EXPECT_FALSE(b.fake()["laser"].get<bool>());
  // Feedback: validating first, then uploading and running with the program name.
  const auto fb = exec.feedback();
  ASSERT_GE(fb.size(), 2u);
  bool running = false;
  double last_elapsed = -1.0;
  for (const auto& f : fb) {
    if (f.state == "running") {
      running = true;
      EXPECT_EQ(f.program, "LAAM_PRINT");
      EXPECT_GE(f.elapsed, last_elapsed);
      last_elapsed = f.elapsed;
    }
  }
  EXPECT_TRUE(running);
}

TEST(RapidBridge, ActionProgramOutsideEnvelopeIsAbortedAndNeverSent) {
  Bridge& b = *g_bridge;
  laam_test::ExecuteClient exec;
  ASSERT_TRUE(exec.waitForServer(60.0));
  const int starts_before = b.fake()["starts"].get<int>();
  const std::size_t requests_before = b.fake()["requests"].size();
  auto path = Bridge::square();
  path.segments[1].end.x = 0.9;
  path.segments[2].start.x = 0.9;
  exec.send(path);
  const State state = exec.waitDone(10.0);
  ASSERT_EQ(state.state_, State::ABORTED) << state.toString();
  const auto r = exec.result();
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->success);
  EXPECT_NE(r->message.find("rejected program request"), std::string::npos) << r->message;
  EXPECT_NE(r->message.find("outside the work envelope"), std::string::npos) << r->message;
  EXPECT_EQ(state.getText(), r->message);
  EXPECT_EQ(b.fake()["starts"].get<int>(), starts_before);
  const auto requests = b.fake()["requests"].get<std::vector<std::string>>();
  for (std::size_t i = requests_before; i < requests.size(); ++i) {
    EXPECT_EQ(requests[i].find("PUT "), std::string::npos) << requests[i];
    EXPECT_EQ(requests[i].find("action=loadmod"), std::string::npos) << requests[i];
  }
}

TEST(RapidBridge, ActionCancelMidProgramStopsWithLaserOffConfirmed) {
  Bridge& b = *g_bridge;
  laam_test::ExecuteClient exec;
  ASSERT_TRUE(exec.waitForServer(60.0));
  b.fakeControl("/fake/run_time?seconds=60");
  exec.send(Bridge::square());
  ASSERT_TRUE(b.waitFor([&] { return b.fake()["laser"].get<bool>(); }, 10.0)) << b.lastEvent();
  ASSERT_EQ(exec.client().getState().state_, State::ACTIVE);
  exec.client().cancelGoal();
  const State state = exec.waitDone(15.0);
  ASSERT_EQ(state.state_, State::PREEMPTED) << state.toString() << ": " << state.getText();
  const auto r = exec.result();
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->success);
  EXPECT_TRUE(r->laser_off_confirmed);
  EXPECT_EQ(r->program, "LAAM_PRINT");
  EXPECT_NE(r->message.find("stop requested: program stopped, laser off confirmed"), std::string::npos) << r->message;
  expectLaserOffAndStopped(b);
  bool stopping = false;
  for (const auto& f : exec.feedback()) stopping = stopping || f.state == "stopping";
  EXPECT_TRUE(stopping);
}

TEST(RapidBridge, ActionSecondGoalWhileBusyIsAbortedNotQueued) {
  Bridge& b = *g_bridge;
  laam_test::ExecuteClient first, second;
  ASSERT_TRUE(first.waitForServer(60.0));
  ASSERT_TRUE(second.waitForServer(60.0));
  b.fakeControl("/fake/run_time?seconds=60");
  first.send(Bridge::square());
  ASSERT_TRUE(b.waitFor([&] { return b.fake()["running"].get<bool>(); }, 10.0)) << b.lastEvent();
  const int starts = b.fake()["starts"].get<int>();
  auto other = Bridge::square(0.01);
  other.cycle = 2;
  second.send(other);
  const State state = second.waitDone(10.0);
  ASSERT_EQ(state.state_, State::ABORTED) << state.toString();
  ASSERT_TRUE(second.result());
  EXPECT_NE(second.result()->message.find("LAAM_PRINT is still running"), std::string::npos)
      << second.result()->message;
  EXPECT_FALSE(second.result()->success);
  // The first one is unaffected and still runs; nothing was queued behind it.
  EXPECT_EQ(first.client().getState().state_, State::ACTIVE);
  EXPECT_TRUE(b.fake()["running"].get<bool>());
  first.client().cancelGoal();
  ASSERT_EQ(first.waitDone(15.0).state_, State::PREEMPTED);
  EXPECT_TRUE(first.result()->laser_off_confirmed);
  ros::WallDuration(1.0).sleep();
  EXPECT_EQ(b.fake()["starts"].get<int>(), starts);  // the rejected goal never started later
  expectLaserOffAndStopped(b);
}

// Last: unloading the nodelet (what ROS shutdown does) must stop the program and switch off.
TEST(RapidBridge, NodeletShutdownEndsWithLaserOff) {
  Bridge& b = *g_bridge;
  startLongProgram(b);
  nodelet::NodeletUnload unload;
  unload.request.name = "/rapid_bridge";
  ASSERT_TRUE(ros::service::call("/laam_manager/unload_nodelet", unload));
  EXPECT_TRUE(unload.response.success);
  const auto status = b.fake();
  EXPECT_FALSE(status["laser"].get<bool>());
  EXPECT_FALSE(status["running"].get<bool>());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_rapid_bridge");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  int result = 1;
  {
    Bridge bridge;
    g_bridge = &bridge;
    result = RUN_ALL_TESTS();
    g_bridge = nullptr;
  }
  spinner.stop();
  ros::shutdown();
  return result;
}
