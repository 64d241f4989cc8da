// plan_correction's printed summary of a plan (report/plan_summary.hpp) on a hand-made plan.
#include <gtest/gtest.h>

#include "laam_correction/report/plan_summary.hpp"

using namespace laam;

TEST(PlanSummary, LinesForPointsDeltaHLayersTimeAndWarnings) {
  CorrectionPlan p;
  p.filter_stats.input = 100;
  p.filter_stats.non_finite = 2;
  p.filter_stats.after_voxel = 90;
  p.filter_stats.outliers = 3;
  p.points_inside = 80;
  p.z_min = -0.0005;
  p.z_max = 0.0012;
  p.delta_h = 0.0017;
  p.layer_height = 0.0005;
  p.correct = true;
  LayerPlan l;
  l.index = 0;
  l.z_ref = 0.0;
  l.above.resize(40);
  l.region_area = 52.7e-6;
  ToolSegment seg;
  seg.end = Point3(0.01, 0, 0);
  seg.laser_on = true;
  l.toolpath.segments.push_back(seg);
  p.layers.push_back(l);
  p.times.total = 0.150;
  p.times.filter = 0.050;
  p.warnings = {"something odd"};
  EXPECT_EQ(
      formatPlanSummary(p),
      "points: 100 read, 2 non-finite dropped, 90 after voxel grid, 3 outliers removed, 80 inside the cross-section\n"
      "delta h = 1.700 mm (z -0.500 .. 1.200 mm), h = 0.500 mm -> correction required\n"
      "  layer 1: z_ref 0.000 mm, 40 points above, 0 clusters, region 52.7 mm^2, laser-on 10.0 mm, laser-off 0.0 mm, 1 "
      "segments\n"
      "planning time: 150.0 ms total (filter 50.0 ms, 100.0 ms per correction layer; paper: 3060 ms)\n"
      "warning: something odd\n");
  p.layers.clear();
  p.correct = false;
  p.warnings.clear();
  EXPECT_NE(formatPlanSummary(p).find("-> no correction required\n"), std::string::npos);
  EXPECT_NE(formatPlanSummary(p).find("(filter 50.0 ms, 0.0 ms per correction layer;"), std::string::npos);
  // The decision, the rim band and the unmeasured area, when there are any.
  p.decision = "delta h 0.300 mm <= h 0.500 mm: no correction";
  p.rim_band = 0.001;
  p.rim_points = 12;
  p.rim_z_max = 0.0021;
  p.rim_deviation = 0.0009;
  p.unmeasured_distance = 0.001;
  p.unmeasured_area = 151.6e-6;
  const std::string t = formatPlanSummary(p);
  EXPECT_NE(t.find("decision: delta h 0.300 mm <= h 0.500 mm: no correction\n"), std::string::npos) << t;
  EXPECT_NE(t.find("rim deviation 0.900 mm (not in delta h)"), std::string::npos) << t;
  EXPECT_NE(t.find("unmeasured (no scan point within 1.000 mm): 151.6 mm^2, 0 polygon(s), laser off there"),
            std::string::npos)
      << t;
}
