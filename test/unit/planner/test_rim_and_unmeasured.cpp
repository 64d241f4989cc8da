// The delta h decided on (rims left out, the part's top, spatter) and the unmeasured surface
// (issues 17.1, 17.2, 13.5): what the plan reports is what it decided, and the laser stays off
// where the scan has no point within the set distance.
#include <gtest/gtest.h>

#include <cmath>

#include "laam_correction/planner/correction_planner.hpp"
#include "test_helpers.hpp"

using namespace laam;

namespace {

// A 30 x 30 mm block with a 10 x 10 mm through-hole at its centre.
PolygonWithHoles holedBlock() {
  PolygonWithHoles p = makeRectangle(0, 0, 0.030, 0.030);
  p.holes.push_back(makeRectangle(0, 0, 0.010, 0.010).outer);
  return p;
}

// Distance to the holed block's nearest boundary (outer wall or hole), m.
double wallDistance(double x, double y) {
  const double outer = 0.015 - std::max(std::abs(x), std::abs(y));
  const double hole = std::max(std::abs(x), std::abs(y)) - 0.005;
  return std::min(outer, hole);
}

// The holed block after cycle 1 (4 layers, target 2.0 mm): the top at `top` with a shallow
// low quadrant `dent` below it, and rims `rim` above it within 0.7 mm of every boundary.
Cloud::Ptr holedScan(double top, double dent, double rim) {
  Cloud::Ptr c(new Cloud);
  for (double x = -0.01485; x < 0.015; x += 0.0003)
    for (double y = -0.01485; y < 0.015; y += 0.0003) {
      const double d = wallDistance(x, y);
      if (d < 0) continue;
      double z = top;
      if (x > 0.006 && y > 0.006) z -= dent;
      if (d < 0.0007) z = top + rim;
      c->push_back(pcl::PointXYZ(x, y, z));
    }
  return c;
}

PlannerParams noFilter() {
  PlannerParams p;
  p.filter.outlier_mean_k = 0;  // the synthetic rims are not outliers; keep every point
  return p;
}

}  // namespace

TEST(DeltaHDecided, RimsAlongWallsAndHolesAreLeftOutAndReported) {
  const double h = 0.0005;
  // Rims 0.795 mm above a flat 2.0 mm top: the holed block.
  const auto scan = holedScan(0.002, 0.0, 0.000795);
  PlannerParams p = noFilter();
  p.edge_margin = 0.0;  // the paper's statistics: the rims set delta h
  const CorrectionPlan paper = planCorrection(*scan, holedBlock(), p);
  EXPECT_NEAR(paper.delta_h, 0.000795, 1e-6);
  EXPECT_TRUE(paper.correct);
  p.edge_margin = 0.001;  // the beam radius: both the outer wall's and the hole's rims left out
  const CorrectionPlan plan = planCorrection(*scan, holedBlock(), p);
  EXPECT_LT(plan.delta_h, 1e-6);
  EXPECT_FALSE(plan.correct);
  EXPECT_TRUE(plan.layers.empty());
  EXPECT_GT(plan.rim_points, 1000u);
  EXPECT_NEAR(plan.rim_deviation, 0.000795, 1e-6);
  EXPECT_NEAR(plan.rim_z_max, 0.002795, 1e-6);
  EXPECT_NE(plan.decision.find("no correction"), std::string::npos) << plan.decision;
  EXPECT_NE(plan.decision.find("rim deviation 0.795 mm"), std::string::npos) << plan.decision;
  EXPECT_LE(plan.delta_h, h);
}

TEST(DeltaHDecided, TheDeltaHShownIsTheOneDecidedOn) {
  const double h = 0.0005;
  // A low quadrant 1.2 mm deep, rims above: whatever max_top and edge margin, correct is
  // exactly delta_h > h and K follows the shown delta h.
  const auto scan = holedScan(0.002, 0.0012, 0.0008);
  for (double margin : {0.0, 0.001})
    for (double top : {std::numeric_limits<double>::infinity(), 0.0025, 0.002, 0.0012}) {
      PlannerParams p = noFilter();
      p.edge_margin = margin;
      p.max_top = top;
      const CorrectionPlan plan = planCorrection(*scan, holedBlock(), p);
      SCOPED_TRACE("margin " + std::to_string(margin) + " max_top " + std::to_string(top));
      EXPECT_EQ(plan.correct, plan.delta_h > h);
      EXPECT_EQ(plan.correct, !plan.layers.empty());
      EXPECT_EQ(static_cast<int>(plan.layers.size()), correctionLayerCount(plan.delta_h, h));
      for (const auto& l : plan.layers) EXPECT_LE(l.z_ref, top + 1e-9) << "no plane above the part's top";
      EXPECT_NEAR(plan.delta_h, std::max(0.0, std::min(plan.z_top, top) - plan.z_min), 1e-12);
      if (plan.z_max > top) EXPECT_NEAR(plan.above_top, plan.z_max - top, 1e-12);
    }
  // The tapered-block case: the top 0.575 mm above the lowest point but only 0.3 mm of that
  // below the part's top. Shown and decided: 0.3 mm, no correction, and the reason says why.
  Cloud::Ptr taper(new Cloud);
  for (double x = -0.009; x < 0.009; x += 0.0003)
    for (double y = -0.009; y < 0.009; y += 0.0003)
      taper->push_back(pcl::PointXYZ(x, y, 0.0057 + 0.000575 * (x + 0.009) / 0.018));
  PlannerParams p = noFilter();
  p.edge_margin = 0.0;
  p.max_top = 0.006;
  const CorrectionPlan plan = planCorrection(*taper, makeRectangle(0, 0, 0.018, 0.018), p);
  EXPECT_NEAR(plan.delta_h, 0.0003, 2e-5);
  EXPECT_FALSE(plan.correct);
  EXPECT_GT(plan.above_top, 0.0002);
  EXPECT_FALSE(plan.warnings.empty());
}

TEST(DeltaHDecided, SpatterDoesNotSetTheFillTop) {
  const double h = 0.0005;
  // A flat top with a 1.2 mm deep quadrant, and a spatter blob of 9 points 1.5 mm high.
  auto scan = holedScan(0.002, 0.0012, 0.0);
  for (int i = 0; i < 9; ++i) scan->push_back(pcl::PointXYZ(-0.01 + 0.0003 * (i % 3), 0.01 + 0.0003 * (i / 3), 0.0035));
  PlannerParams p = noFilter();
  p.top_fraction = 0.0;  // the paper: the blob sets the top
  const CorrectionPlan paper = planCorrection(*scan, holedBlock(), p);
  EXPECT_NEAR(paper.z_top, 0.0035, 1e-6);
  EXPECT_EQ(paper.layers.size(), 5u);  // planes up to 3.3 mm: the part filled 1.3 mm above its top
  p.top_fraction = 0.002;
  const CorrectionPlan plan = planCorrection(*scan, holedBlock(), p);
  EXPECT_NEAR(plan.z_top, 0.002, 1e-6);
  EXPECT_NEAR(plan.z_max, 0.0035, 1e-6);
  ASSERT_EQ(plan.layers.size(), 2u);
  // Filled up to the top plane below 2.0 mm: the part ends the cycle at most h/2 above its
  // nominal top on average (each filled point between z_ref and z_ref + h).
  EXPECT_LE(plan.layers.back().z_ref + 0.5 * h, 0.002 + 0.5 * h + 1e-9);
  EXPECT_NE(plan.decision.find("fill top 2.000 mm"), std::string::npos) << plan.decision;
}

namespace {
// Length of the laser-on path farther than d from every point of `cloud` (xy), sampled every 0.1 mm.
std::pair<double, double> unmeasuredOnLength(const CorrectionPlan& plan, const Cloud& cloud, double d) {
  double total = 0.0, off = 0.0;
  for (const auto& s : plan.toolpath.segments) {
    if (!s.laser_on) continue;
    const double len = (s.end - s.start).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / 0.0001)));
    for (int i = 0; i < n; ++i) {
      const Point2 p = (s.start + (i + 0.5) / n * (s.end - s.start)).head<2>();
      double best = 1e9;
      for (const auto& q : cloud.points) best = std::min(best, std::hypot(q.x - p.x(), q.y - p.y()));
      total += len / n;
      if (best > d) off += len / n;
    }
  }
  return {total, off};
}
}  // namespace

TEST(UnmeasuredSurface, LaserStaysOffWhereTheScanHasNoPoint) {
  // A round part (radius 12 mm, a 1 mm deep dent) under a 30 x 30 mm square section: the
  // corners were never measured.
  Cloud::Ptr scan(new Cloud);
  for (double x = -0.012; x <= 0.012; x += 0.0003)
    for (double y = -0.012; y <= 0.012; y += 0.0003)
      if (std::hypot(x, y) <= 0.012) scan->push_back(pcl::PointXYZ(x, y, x > 0 ? 0.001 : 0.0));
  const PolygonWithHoles square = makeRectangle(0, 0, 0.030, 0.030);
  PlannerParams p = noFilter();
  p.edge_margin = 0.0;
  p.allow_unmeasured = true;  // as before: the corners get laser-on
  const CorrectionPlan before = planCorrection(*scan, square, p);
  ASSERT_TRUE(before.correct);
  const auto b = unmeasuredOnLength(before, *scan, 0.001);
  EXPECT_GT(b.second, 0.2 * b.first) << "the corners are deposited on blind";
  EXPECT_TRUE(before.unmeasured_allowed);
  EXPECT_FALSE(before.warnings.empty());

  p.allow_unmeasured = false;  // the default
  const CorrectionPlan plan = planCorrection(*scan, square, p);
  ASSERT_TRUE(plan.correct);
  const auto a = unmeasuredOnLength(plan, *scan, 0.001);
  EXPECT_GT(a.first, 0.05) << "the measured dent is still corrected";
  EXPECT_EQ(a.second, 0.0) << "laser-on over unmeasured surface";
  // The unmeasured area: the square less the disc grown by about 1 mm (900 - pi 13^2 = 369 mm^2),
  // the cells making it a little larger, never smaller than the square less the disc grown by d.
  EXPECT_GT(plan.unmeasured_area, 0.030 * 0.030 - kPi * 0.013 * 0.013 - 1e-12);
  EXPECT_LT(plan.unmeasured_area, 0.030 * 0.030 - kPi * 0.012 * 0.012);
  EXPECT_FALSE(plan.unmeasured.empty());
  EXPECT_NEAR(plan.unmeasured_area, area(plan.unmeasured), 1e-12);
  bool warned = false;
  for (const auto& w : plan.warnings) warned |= w.find("kept off") != std::string::npos;
  EXPECT_TRUE(warned);
  for (const auto& l : plan.layers) EXPECT_LE(l.region_area, area(square) - plan.unmeasured_area + 1e-9);
}

TEST(UnmeasuredSurface, AFullScanHasNoneAndBadDistancesAreRefused) {
  Cloud::Ptr scan(new Cloud);
  for (double x = -0.01485; x < 0.015; x += 0.0003)
    for (double y = -0.01485; y < 0.015; y += 0.0003) scan->push_back(pcl::PointXYZ(x, y, x > 0 ? 0.001 : 0.0));
  PlannerParams p = noFilter();
  const CorrectionPlan plan = planCorrection(*scan, makeRectangle(0, 0, 0.030, 0.030), p);
  EXPECT_EQ(plan.unmeasured_area, 0.0);
  EXPECT_TRUE(plan.unmeasured.empty());
  p.unmeasured_distance = 0.0;
  EXPECT_THROW(planCorrection(*scan, makeRectangle(0, 0, 0.030, 0.030), p), PlanningError);
}
