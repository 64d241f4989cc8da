// Deposition twin: mass balance, track geometry, slow-down build-up, capture gate, volume error,
// seeded flow noise, and the paper's open-loop build (1767.6 mm^3, saddle).
#include <gtest/gtest.h>

#include <cmath>

#include "laam_correction/report/scan_volume_error.hpp"
#include "laam_correction/twin/deposition_twin.hpp"
#include "laam_correction/twin/twin_scan.hpp"
#include "twin_test_params.hpp"

using namespace laam;

namespace {

DepositionParams quiet() { return laam_test::quietDeposition(); }

double mapVolume(const HeightGrid& g, double z0 = 0.0) {
  double s = 0;
  for (float z : g.z) s += z - z0;
  return s * g.resolution * g.resolution;
}

// Mean height over a box (m).
double meanIn(const HeightGrid& g, double x0, double x1, double y0, double y1) {
  double s = 0;
  int n = 0;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const double x = g.cellX(ix), y = g.cellY(iy);
      if (x >= x0 && x <= x1 && y >= y0 && y <= y1) s += g.at(ix, iy), ++n;
    }
  return s / n;
}

}  // namespace

TEST(HeightGrid, SizeAndBilinearSample) {
  HeightGrid g = makeHeightGrid(-0.001, 0.001, 0.0, 0.001, 1e-4, 0.5);
  EXPECT_EQ(g.width, 21);
  EXPECT_EQ(g.height, 11);
  g.at(10, 5) = 1.5f;
  EXPECT_NEAR(g.sample(0.0, 0.0005), 1.5, 1e-6);
  EXPECT_NEAR(g.sample(0.00005, 0.0005), 1.0, 1e-6);  // half way to a 0.5 neighbour
  EXPECT_NEAR(g.sample(1.0, 1.0), 0.5, 1e-6);         // clamped outside
  EXPECT_THROW(makeHeightGrid(0, 0, 0, 1, 1e-4), std::invalid_argument);
  EXPECT_THROW(makeHeightGrid(0, 1, 0, 1, 0.0), std::invalid_argument);
}

TEST(DepositionTwin, DwellDepositsRateTimesTime) {
  const DepositionParams p = quiet();
  DepositionTwin twin(makeHeightGrid(-0.005, 0.005, -0.005, 0.005, 1e-4), p);
  twin.depositMove(Point3(0, 0, 0), Point3(0, 0, 0), 0.0, 0.2);
  const double expected = 7.7e-3 / 60.0 / 8190.0 * p.catchment_efficiency * 0.2;
  EXPECT_NEAR(twin.depositedVolume(), expected, 1e-6 * expected);
  EXPECT_NEAR(mapVolume(twin.map()), expected, 1e-4 * expected);
  // Material sits under the beam: the centre is the highest point, nothing beyond 1.5 mm.
  EXPECT_NEAR(twin.map().maxZ(), twin.map().sample(0, 0), 1e-9);
  EXPECT_EQ(twin.map().sample(0.0017, 0), 0.0);
}

TEST(DepositionTwin, TrackCrossSectionIsRateOverSpeed) {
  DepositionParams p = quiet();
  DepositionTwin twin(makeHeightGrid(-0.005, 0.005, -0.02, 0.02, 1e-4), p);
  const double v = 0.02;
  twin.depositMove(Point3(0, -0.015, 0), Point3(0, 0.015, 0), 0.0, 0.03 / v);
  // Cross-section area in the middle of the track = Q / v.
  const HeightGrid& g = twin.map();
  const int iy = int(std::lround((0.0 - g.origin_y) / g.resolution));
  double area = 0;
  for (int ix = 0; ix < g.width; ++ix) area += g.at(ix, iy) * g.resolution;
  const double expected = nominalDepositionRate(p) / v;
  EXPECT_NEAR(area, expected, 0.01 * expected);
  // Track width ~ beam diameter: height at 1 mm from the axis is e^-2 of the peak (Gaussian, D = 4 sigma).
  EXPECT_NEAR(g.sample(0.001, 0.0) / g.sample(0.0, 0.0), std::exp(-2.0), 0.01);
}

TEST(DepositionTwin, SlowDownAtTrackEndsBuildsUp) {
  const DepositionParams p = quiet();
  DepositionTwin twin(makeHeightGrid(-0.005, 0.005, -0.02, 0.02, 1e-4), p);
  ToolPath path;
  ToolSegment s;
  s.start = Point3(0, -0.015, 0);
  s.end = Point3(0, 0.015, 0);
  s.laser_on = true;
  s.speed = 0.02;
  path.segments.push_back(s);
  MotionProfile m;
  m.acceleration = 0.05;
  m.fine_point_dwell = 0.0;
  const double t = executeToolPath(twin, path, m, 0.0);
  EXPECT_NEAR(t, 0.03 / 0.02 + 0.02 / 0.05, 1e-9);  // trapezoid: L/v + v/a
  // 2 mm from each end the speed is sqrt(2 a s) = 14 mm/s: about 1.4 x the material.
  const double mid = twin.map().sample(0, 0);
  EXPECT_GT(twin.map().sample(0, -0.013), 1.25 * mid);
  EXPECT_GT(twin.map().sample(0, 0.013), 1.25 * mid);
  // Mass balance: the whole time at the nominal rate.
  EXPECT_NEAR(twin.depositedVolume(), nominalDepositionRate(p) * t, 1e-6 * nominalDepositionRate(p) * t);
}

TEST(DepositionTwin, NoDepositOutsideCaptureWindow) {
  DepositionTwin twin(makeHeightGrid(-0.005, 0.005, -0.005, 0.005, 1e-4), quiet());
  twin.depositMove(Point3(0, 0, 0.05), Point3(0, 0, 0.05), 0.0, 1.0);  // laser fired 50 mm above
  EXPECT_EQ(twin.depositedVolume(), 0.0);
  EXPECT_EQ(twin.map().maxZ(), 0.0);
}

// A track along the edge of a 5 mm wall: the part of the footprint beyond the edge lies 5 mm
// below the melt pool, so that powder falls past (lost) instead of coating the wall's side.
TEST(DepositionTwin, PowderMissingAWallFallsPastIt) {
  auto wall = [] {
    HeightGrid g = makeHeightGrid(-0.005, 0.005, -0.005, 0.005, 1e-4);
    for (int iy = 0; iy < g.height; ++iy)
      for (int ix = 0; ix < g.width; ++ix)
        if (g.cellX(ix) < 0.0) g.at(ix, iy) = 0.005f;
    return g;
  };
  DepositionParams p = quiet();
  p.capture_depth = 0.002;
  DepositionTwin gated(wall(), p);
  gated.depositMove(Point3(-0.0003, -0.003, 0.005), Point3(-0.0003, 0.003, 0.005), 0.0, 0.3);
  p.capture_depth = 0.0;
  DepositionTwin open(wall(), p);
  open.depositMove(Point3(-0.0003, -0.003, 0.005), Point3(-0.0003, 0.003, 0.005), 0.0, 0.3);
  // Beside the wall (x > 0) the substrate stays bare with the gate, and gets material without it.
  EXPECT_EQ(gated.map().sample(0.0005, 0.0), 0.0);
  EXPECT_GT(open.map().sample(0.0005, 0.0), 1e-5);
  // The lost share is missing from the mass balance; what was kept is on the map.
  const double full = nominalDepositionRate(p) * 0.3;
  EXPECT_NEAR(open.depositedVolume(), full, 1e-6 * full);
  EXPECT_LT(gated.depositedVolume(), 0.8 * full);
  EXPECT_GT(gated.depositedVolume(), 0.4 * full);
  EXPECT_NEAR(mapVolume(gated.map()) - mapVolume(wall()), gated.depositedVolume(), 1e-3 * full);
}

// Surface tension flattens the pool: with levelling a dwell leaves a flatter top under the beam,
// and levelling only moves material (same volume on the map).
TEST(DepositionTwin, PoolLevellingFlattensAndKeepsVolume) {
  DepositionParams p = quiet();
  DepositionTwin bare(makeHeightGrid(-0.005, 0.005, -0.005, 0.005, 1e-4), p);
  p.pool_levelling_time = 0.05;
  DepositionTwin level(makeHeightGrid(-0.005, 0.005, -0.005, 0.005, 1e-4), p);
  bare.depositMove(Point3(0, 0, 0), Point3(0, 0, 0), 0.0, 0.3);
  level.depositMove(Point3(0, 0, 0), Point3(0, 0, 0), 0.0, 0.3);
  EXPECT_NEAR(level.depositedVolume(), bare.depositedVolume(), 1e-9 * bare.depositedVolume());
  EXPECT_NEAR(mapVolume(level.map()), level.depositedVolume(), 1e-3 * level.depositedVolume());
  const double bare_drop = bare.map().sample(0, 0) - bare.map().sample(0.0008, 0);
  const double level_drop = level.map().sample(0, 0) - level.map().sample(0.0008, 0);
  EXPECT_LT(level_drop, 0.5 * bare_drop);
  EXPECT_LT(level.map().maxZ(), bare.map().maxZ());
}

TEST(DepositionTwin, HeatAccumulationAddsMaterialOnRevisit) {
  DepositionParams p = quiet();
  p.heat_gain = 2.0;
  DepositionTwin hot(makeHeightGrid(-0.005, 0.005, -0.005, 0.005, 1e-4), p);
  hot.depositMove(Point3(0, 0, 0), Point3(0, 0, 0), 0.0, 0.2);
  const double first = hot.depositedVolume();
  hot.depositMove(Point3(0.001, 0, 0), Point3(0.001, 0, 0), 0.3, 0.5);  // neighbour, 0.1 s later
  EXPECT_GT(hot.depositedVolume() - first, 1.1 * first);
  DepositionTwin cold(makeHeightGrid(-0.005, 0.005, -0.005, 0.005, 1e-4), p);
  cold.depositMove(Point3(0.001, 0, 0), Point3(0.001, 0, 0), 0.3, 0.5);
  EXPECT_LT(cold.depositedVolume(), hot.depositedVolume() - first);
}

TEST(DepositionTwin, FlowNoiseIsSeeded) {
  DepositionParams p = quiet();
  p.flow_noise = 0.05;
  auto run = [&](std::uint32_t seed) {
    p.seed = seed;
    DepositionTwin t(makeHeightGrid(-0.005, 0.005, -0.02, 0.02, 1e-4), p);
    t.depositMove(Point3(0, -0.015, 0), Point3(0, 0.015, 0), 0.0, 1.5);
    return t.map();
  };
  const HeightGrid a = run(7), b = run(7), c = run(8);
  EXPECT_EQ(a.z, b.z);
  EXPECT_NE(a.z, c.z);
}

TEST(DepositionTwin, RejectsBadInput) {
  DepositionParams p = quiet();
  p.catchment_efficiency = 1.5;
  EXPECT_THROW(DepositionTwin(makeHeightGrid(0, 0.01, 0, 0.01, 1e-4), p), std::invalid_argument);
  p = quiet();
  p.capture_depth = -0.001;
  EXPECT_THROW(DepositionTwin(makeHeightGrid(0, 0.01, 0, 0.01, 1e-4), p), std::invalid_argument);
  p = quiet();
  p.pool_levelling_time = -1.0;
  EXPECT_THROW(DepositionTwin(makeHeightGrid(0, 0.01, 0, 0.01, 1e-4), p), std::invalid_argument);
  DepositionTwin twin(makeHeightGrid(0, 0.01, 0, 0.01, 1e-4), quiet());
  EXPECT_THROW(twin.depositMove(Point3(0, 0, 0), Point3(0, 0, 0), 1.0, 0.5), std::invalid_argument);
  EXPECT_THROW(twin.depositMove(Point3(NAN, 0, 0), Point3(0, 0, 0), 0.0, 0.5), std::invalid_argument);
}

TEST(VolumeError, PrismAgainstFlatMap) {
  const HeightGrid g = makeHeightGrid(-0.01, 0.01, -0.01, 0.01, 1e-4, 0.0);
  // A 10 x 10 mm, 1 mm tall prism missing entirely: 100 mm^3 of error (one cell row of slack).
  const double e = absoluteVolumeError(g, nominalPrism(makeRectangle(0, 0, 0.01, 0.01), 0.0, 0.001));
  EXPECT_NEAR(e, 1e-7, 0.03e-7);
  // A map that is 0.2 mm too high everywhere: error = 0.2 mm * map area outside + 0.8 mm inside.
  HeightGrid h = g;
  for (auto& z : h.z) z = 0.0002f;
  const double area_map = h.width * h.height * h.resolution * h.resolution;
  const double e2 = absoluteVolumeError(h, nominalPrism(makeRectangle(0, 0, 0.01, 0.01), 0.0, 0.001));
  EXPECT_NEAR(e2, 0.0002 * (area_map - 1e-4) + 0.0008 * 1e-4, 0.03 * e2);
}

TEST(OpenLoopBuild, NominalLayerIsZigzagAtLayerHeight) {
  OpenLoopBuild b;
  const ToolPath l3 = nominalLayer(b, 3);
  ASSERT_FALSE(l3.segments.empty());
  int on = 0;
  double on_length = 0;
  for (const auto& s : l3.segments) {
    EXPECT_NEAR(s.start.z(), 3 * 0.0005, 1e-12);
    if (s.laser_on) {
      ++on;
      EXPECT_NEAR(s.speed, 0.02, 1e-12);
      on_length += (s.end - s.start).norm();
    }
  }
  // Lines every 1 mm across 30 mm; the one through the corner is clipped to half its length.
  EXPECT_NEAR(on_length, 30.5 * 0.030, 0.6 * 0.030);
  on = int(std::lround(on_length / 0.030));
  EXPECT_GE(on, 30);  // 1 mm hatch over 30 mm
  EXPECT_LE(on, 31);
  // The tracks are 1 mm apart.
  std::vector<double> xs;
  for (const auto& s : l3.segments)
    if (s.laser_on) xs.push_back(0.5 * (s.start.x() + s.end.x()));
  for (std::size_t i = 1; i < xs.size(); ++i) EXPECT_NEAR(std::abs(xs[i] - xs[i - 1]), 0.001, 5e-5);
}

// The paper's uncorrected part (Sec. 4.1): 32 layers, 30 x 30 mm, 1 mm hatch, 20 mm/s ends with
// 1767.6 mm^3 on the paper's measure (the final on-machine scan inside the footprint) and a
// saddle. The twin's defaults were fitted to land on it (docs/experiment.md); this checks +-15 %
// and the mechanisms the fit rests on: layers growing more than the programmed 0.5 mm, build-up
// toward the track ends, the first and last tracks low.
TEST(OpenLoopBuild, PaperUncorrectedPartOnThePapersMeasureAndSaddle) {
  const OpenLoopBuild b;
  const OpenLoopResult r = simulateOpenLoopBuild(b, DepositionParams(), MotionProfile());
  const double H = 0.016, paper = 1767.6e-9;
  EXPECT_NEAR(r.nominal_volume, 14400e-9, 1e-12);
  const AssembledScan scan =
      scanTwin(r.map, Point3(-0.015, -0.015, 0), Point3(0.015, 0.015, 0), H, TwinScanParams{}, 1);
  const double measured = scanVolumeError(*scan.cloud, {b.section}, H).volume;
  EXPECT_GT(measured, 0.85 * paper) << measured * 1e9 << " mm^3";
  EXPECT_LT(measured, 1.15 * paper) << measured * 1e9 << " mm^3";
  const HeightGrid& g = r.map;
  const double centre = meanIn(g, -0.003, 0.003, -0.003, 0.003);
  const double track_ends = meanIn(g, -0.010, 0.010, 0.013, 0.0145);  // where the robot slows
  const double track_ends2 = meanIn(g, -0.010, 0.010, -0.0145, -0.013);
  const double sides = meanIn(g, 0.013, 0.0145, -0.010, 0.010);  // first / last tracks
  const double sides2 = meanIn(g, -0.0145, -0.013, -0.010, 0.010);
  // Layers grow 0.53..0.59 mm instead of 0.5 mm (catchment), the track ends rise above the centre
  // (dwell, deceleration, heat at the turnarounds), the sides fall below it (one neighbour only).
  EXPECT_GT(centre - H, 32 * 0.00003);
  EXPECT_LT(centre - H, 32 * 0.00009);
  EXPECT_GT(track_ends - centre, 0.00025);
  EXPECT_GT(track_ends2 - centre, 0.00025);
  EXPECT_LT(sides - centre, -0.0001);
  EXPECT_LT(sides2 - centre, -0.0001);
  // With the programmed layer growth (catchment for 0.5 mm layers) the same build measures far
  // less: the fit rests on the layer growth, not on an arbitrary scale.
  DepositionParams half_mm;
  half_mm.catchment_efficiency = 0.52;
  const OpenLoopResult r0 = simulateOpenLoopBuild(b, half_mm, MotionProfile());
  const AssembledScan scan0 =
      scanTwin(r0.map, Point3(-0.015, -0.015, 0), Point3(0.015, 0.015, 0), H, TwinScanParams{}, 1);
  EXPECT_LT(scanVolumeError(*scan0.cloud, {b.section}, H).volume, 0.4 * paper);
  EXPECT_NEAR(meanIn(r0.map, -0.003, 0.003, -0.003, 0.003), H, 0.0005);
}
