// A tool path deposited through the RAPID writer and interpreter (the emulated controller's motion).
#include <gtest/gtest.h>

#include "laam_correction/twin/rapid_twin.hpp"
#include "twin_test_params.hpp"

using namespace laam;

namespace {

DepositionParams quiet() { return laam_test::quietDeposition(); }

ToolSegment seg(Point3 a, Point3 b, bool on) {
  ToolSegment s;
  s.start = a;
  s.end = b;
  s.laser_on = on;
  s.speed = 0.02;
  return s;
}

double heightAt(const HeightGrid& g, double x, double y) { return g.sample(x, y); }

}  // namespace

TEST(RapidTwin, TrackDepositsAlongItsLengthForItsDuration) {
  DepositionTwin twin(makeHeightGrid(-0.03, 0.03, -0.03, 0.03, 1e-4), quiet());
  RapidMotion motion;
  motion.program.laser_switching = RapidPrintOptions::LaserSwitching::Trigger;
  auto task = makeRapidTask(motion);
  ToolPath path;
  path.segments.push_back(seg(Point3(-0.010, 0, 0), Point3(0.010, 0, 0), true));
  const double end = executeToolPathThroughRapid(twin, *task, path, motion, 100.0);
  EXPECT_GT(end, 101.0);  // 1 s of track plus approach and retract
  // On for the 20 mm at 20 mm/s plus the start from standstill (v / 2a = 20 ms at 0.5 m/s^2);
  // the end is a zone point (no slow-down).
  const double on_time = twin.depositedVolume() / nominalDepositionRate(quiet());
  EXPECT_GT(on_time, 1.0);
  EXPECT_LT(on_time, 1.06);
  EXPECT_GT(heightAt(twin.map(), 0.0, 0.0), 1e-4);    // m, material on the track
  EXPECT_LT(heightAt(twin.map(), 0.0, 0.004), 1e-6);  // none 4 mm beside it (beam 2 mm)
  EXPECT_LT(heightAt(twin.map(), 0.014, 0.0), 1e-6);  // none beyond the end
  EXPECT_EQ(task->output(motion.program.laser_output), 0);

  // Fine points (the cell's default): also the stop at the end (20 ms) and both dwells (2 x 25 ms).
  DepositionTwin fine(makeHeightGrid(-0.03, 0.03, -0.03, 0.03, 1e-4), quiet());
  RapidMotion fp;
  ASSERT_EQ(fp.program.laser_switching, RapidPrintOptions::LaserSwitching::FinePoints);
  auto fine_task = makeRapidTask(fp);
  executeToolPathThroughRapid(fine, *fine_task, path, fp, 0.0);
  EXPECT_NEAR(fine.depositedVolume() / nominalDepositionRate(quiet()), 1.0 + 0.02 + 0.02 + 0.025 + 0.025, 0.008);
}

TEST(RapidTwin, TravelMovesDoNotDeposit) {
  DepositionTwin twin(makeHeightGrid(-0.03, 0.03, -0.03, 0.03, 1e-4), quiet());
  RapidMotion motion;
  auto task = makeRapidTask(motion);
  ToolPath path;
  path.segments.push_back(seg(Point3(-0.010, -0.005, 0), Point3(0.010, -0.005, 0), true));
  path.segments.push_back(seg(Point3(0.010, -0.005, 0), Point3(0.010, 0.005, 0), false));
  path.segments.push_back(seg(Point3(0.010, 0.005, 0), Point3(-0.010, 0.005, 0), true));
  double t = executeToolPathThroughRapid(twin, *task, path, motion, 0.0);
  EXPECT_LT(heightAt(twin.map(), 0.0, 0.0), 1e-6);  // between the tracks: nothing
  EXPECT_GT(heightAt(twin.map(), 0.0, 0.005), 1e-4);
  EXPECT_GT(heightAt(twin.map(), 0.0, -0.005), 1e-4);
  // The same task carries on with the next layer from where the robot is.
  const double v = twin.depositedVolume();
  t = executeToolPathThroughRapid(twin, *task, path, motion, t + 1.0);
  EXPECT_NEAR(twin.depositedVolume(), 2.0 * v, 0.02 * v);
}

TEST(RapidTwin, UnreachableTargetFailsWithTheLaserOff) {
  DepositionTwin twin(makeHeightGrid(-0.03, 0.03, -0.03, 0.03, 1e-4), quiet());
  RapidMotion motion;
  auto task = makeRapidTask(motion);
  ToolPath path;
  path.segments.push_back(seg(Point3(-0.010, 0, 0), Point3(3.0, 0, 0), true));  // 3 m away
  EXPECT_THROW(executeToolPathThroughRapid(twin, *task, path, motion, 0.0), std::runtime_error);
  EXPECT_EQ(task->output(motion.program.laser_output), 0);
}

TEST(RapidTwinFaults, ProgramTimeoutStopsWithTheLaserOff) {
  DepositionTwin twin(makeHeightGrid(-0.03, 0.03, -0.03, 0.03, 1e-4), quiet());
  RapidMotion motion;
  ToolPath path;
  path.segments.push_back(seg(Point3(-0.010, 0, 0), Point3(0.030, 0, 0), true));  // 2 s of track
  // The whole program's duration, then a limit that falls inside the track (the retract after
  // it takes about 1.1 s): the laser is on when the time runs out.
  DepositionTwin scratch(makeHeightGrid(-0.03, 0.03, -0.03, 0.03, 1e-4), quiet());
  const double duration = executeToolPathThroughRapid(scratch, *makeRapidTask(motion), path, motion, 0.0);
  motion.max_program_time = duration - 2.0;
  auto task = makeRapidTask(motion);
  try {
    executeToolPathThroughRapid(twin, *task, path, motion, 0.0);
    ADD_FAILURE() << "no timeout";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("still running"), std::string::npos) << e.what();
  }
  EXPECT_EQ(task->output(motion.program.laser_output), 0);
  EXPECT_EQ(task->state(), rapid::RapidTask::State::Stopped);
}

TEST(RapidTwin, FinePointProgramBuildsWhatTheMotionProfileModelBuilds) {
  // The twin's calibration uses laam::MotionProfile (trapezoid, 25 ms dwell with the laser on
  // at both ends of every track); the RAPID program with fine-point switching on the emulated
  // controller (0.5 m/s^2, 25 ms settle) must build the same layer.
  DepositionParams p;  // with heat and noise: the calibrated model
  DepositionTwin a(makeHeightGrid(-0.02, 0.02, -0.02, 0.02, 1e-4), p),
      b(makeHeightGrid(-0.02, 0.02, -0.02, 0.02, 1e-4), p);
  OpenLoopBuild build;
  build.section = makeRectangle(0, 0, 0.020, 0.020);
  const ToolPath layer = nominalLayer(build, 0);
  RapidMotion motion;
  motion.program.laser_switching = RapidPrintOptions::LaserSwitching::FinePoints;
  motion.program.fine_point_dwell = MotionProfile{}.fine_point_dwell;
  auto task = makeRapidTask(motion);
  executeToolPathThroughRapid(a, *task, layer, motion, 0.0);
  executeToolPath(b, layer, MotionProfile{}, 0.0);
  EXPECT_NEAR(a.depositedVolume(), b.depositedVolume(), 0.03 * b.depositedVolume());
  // Mean height over the part, and at a track end, agree within a few per cent of a layer.
  auto mean = [](const HeightGrid& g, double x0, double x1, double y0, double y1) {
    double s = 0;
    int n = 0;
    for (int iy = 0; iy < g.height; ++iy)
      for (int ix = 0; ix < g.width; ++ix)
        if (g.cellX(ix) >= x0 && g.cellX(ix) <= x1 && g.cellY(iy) >= y0 && g.cellY(iy) <= y1) s += g.at(ix, iy), ++n;
    return s / n;
  };
  EXPECT_NEAR(mean(a.map(), -0.009, 0.009, -0.009, 0.009), mean(b.map(), -0.009, 0.009, -0.009, 0.009), 2.5e-5);
  EXPECT_NEAR(mean(a.map(), -0.009, 0.009, 0.008, 0.0095), mean(b.map(), -0.009, 0.009, 0.008, 0.0095), 4e-5);
}
