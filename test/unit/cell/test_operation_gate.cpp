// The robot's one-at-a-time rule (OperationGate): builds, manual steps, pause and resume.
#include <gtest/gtest.h>

#include <stdexcept>

#include "laam_correction/cell/operation_gate.hpp"

using namespace laam;

TEST(OperationGate, OneBuildAtATime) {
  OperationGate g;
  EXPECT_TRUE(g.beginBuild());
  EXPECT_FALSE(g.beginBuild());
  g.endBuild();
  EXPECT_TRUE(g.beginBuild());
}

TEST(OperationGate, PauseOnlyDuringABuildAndResume) {
  OperationGate g;
  GateReply r = g.pause(false);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.message, "no build is running");
  EXPECT_FALSE(g.holding());
  r = g.resume();
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.message, "the build was not paused");
  r = g.pause(true);
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.message, "paused: the build holds before its next layer or step (the running layer finishes)");
  EXPECT_TRUE(g.holding());
  r = g.resume();
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.message, "resumed");
  EXPECT_FALSE(g.holding());
}

TEST(OperationGate, NewBuildClearsAStalePause) {
  OperationGate g;
  g.pause(true);
  EXPECT_TRUE(g.beginBuild());
  EXPECT_FALSE(g.holding());
}

TEST(OperationGate, ManualStepWhenIdle) {
  OperationGate g;
  GateReply r = g.manual("scan", false, [] { return std::string("scanned 5 points"); });
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.message, "scanned 5 points");
  r = g.manual("plan", false, []() -> std::string { throw std::runtime_error("no scan"); });
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.message, "cannot plan: no scan");
  EXPECT_TRUE(g.beginBuild());  // released after either
}

TEST(OperationGate, ManualStepRefusedDuringARunningBuild) {
  OperationGate g;
  ASSERT_TRUE(g.beginBuild());
  bool ran = false;
  const GateReply r = g.manual("scan", true, [&] {
    ran = true;
    return std::string();
  });
  EXPECT_FALSE(ran);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.message, "cannot scan: a build is running (pause it first) or another operation is");
}

TEST(OperationGate, ManualStepDuringAPauseHoldsTheBuild) {
  OperationGate g;
  ASSERT_TRUE(g.beginBuild());
  g.pause(true);
  bool held = false;
  GateReply inner;
  const GateReply r = g.manual("scan", true, [&] {
    g.resume();
    held = g.holding();  // resumed meanwhile: the build still waits for this step
    inner = g.manual("plan", true, [] { return std::string("planned"); });
    return std::string("scanned");
  });
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.message, "scanned");
  EXPECT_TRUE(held);
  EXPECT_FALSE(inner.success);  // not paused any more and the build holds the robot
  EXPECT_EQ(inner.message, "cannot plan: a build is running (pause it first) or another operation is");
  EXPECT_FALSE(g.holding());
}

TEST(OperationGate, OneManualStepAtATimeDuringAPause) {
  OperationGate g;
  ASSERT_TRUE(g.beginBuild());
  g.pause(true);
  GateReply inner;
  g.manual("scan", true, [&] {
    inner = g.manual("plan", true, [] { return std::string("planned"); });
    return std::string("scanned");
  });
  EXPECT_FALSE(inner.success);
  EXPECT_EQ(inner.message, "cannot plan: another manual step is running");
}
