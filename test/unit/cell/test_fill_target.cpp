// Issue 17.2 through the build runner: the holed block's first cycle (4 layers, target 2.0 mm)
// with rims 0.8 mm high along the walls and the hole. The rims must not set the fill target:
// the cycle ends at most h/2 above its nominal top, and the low area is still corrected.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "laam_correction/cell/build_runner.hpp"

using namespace laam;

namespace {

constexpr double kH = 0.0005;

// Distance to the nearest boundary of the 30 x 30 mm block with its 10 x 10 mm hole (m; < 0 outside).
double wallDistance(const Point2& p) {
  const double r = std::max(std::abs(p.x()), std::abs(p.y()));
  return std::min(0.015 - r, r - 0.005);
}

// Nominal layers add one layer everywhere and 0.2 mm more per layer within 0.7 mm of a
// boundary (the rounded, raised rim); one quadrant gets only 0.55 of a layer per nominal layer
// (a low area). A correction layer adds one layer where its laser-on segments pass.
class HoledCell : public CellBackend {
 public:
  HoledCell() : z_(kN * kN, 0.0) {}
  void execute(const ToolPath& path, const std::string& what) override {
    const bool nominal = what.find("correction") == std::string::npos;
    std::vector<int> hit(z_.size(), -1);
    for (int i = 0; i < kN * kN; ++i) {
      const Point2 p = cell(i);
      if (wallDistance(p) < 0) continue;
      if (nominal) {
        const bool low = p.x() > 0.006 && p.y() > 0.006;
        z_[i] += (low ? 0.55 : 1.0) * kH + (wallDistance(p) < 0.0007 ? 0.0002 : 0.0);
        continue;
      }
      for (const auto& s : path.segments) {
        if (!s.laser_on || hit[i] == s.layer) continue;
        const Point2 a = s.start.head<2>(), ab = s.end.head<2>() - a;
        const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        if ((a + t * ab - p).norm() > 0.0005) continue;
        hit[i] = s.layer;
        z_[i] += kH;
      }
    }
  }
  Cloud::Ptr scan(int, const std::string&) override {
    Cloud::Ptr c(new Cloud);
    for (int i = 0; i < kN * kN; ++i)
      if (wallDistance(cell(i)) >= 0) c->push_back(pcl::PointXYZ(cell(i).x(), cell(i).y(), z_[i]));
    return c;
  }
  // Mean and highest point at least 1 mm from every boundary (the part's top, rims aside).
  std::pair<double, double> interior() const {
    double sum = 0.0, hi = -1.0;
    int n = 0;
    for (int i = 0; i < kN * kN; ++i) {
      if (wallDistance(cell(i)) < 0.001) continue;
      sum += z_[i];
      hi = std::max(hi, z_[i]);
      ++n;
    }
    return {sum / n, hi};
  }

 private:
  static constexpr int kN = 100;  // 0.3 mm cells
  static Point2 cell(int i) { return {-0.01485 + 0.0003 * (i % kN), -0.01485 + 0.0003 * (i / kN)}; }
  std::vector<double> z_;
};

BuildSpec holedSpec() {
  BuildSpec s;
  s.section_at = [](double) {
    PolygonWithHoles p = makeRectangle(0, 0, 0.030, 0.030);
    p.holes.push_back(makeRectangle(0, 0, 0.010, 0.010).outer);
    return std::vector<PolygonWithHoles>{p};
  };
  s.layer_height = kH;
  s.cycle_height = 0.002;
  s.total_height = 0.006;
  s.max_cycles = 1;  // the first cycle is the case
  s.correction = true;
  s.planner.filter.outlier_mean_k = 0;
  s.nominal.hatch_angles_rad = {0.0};
  return s;
}

}  // namespace

TEST(FillTarget, RimsDoNotDriveTheFirstCycleAboveItsTop) {
  HoledCell cell;
  const BuildOutcome out = runBuild(holedSpec(), cell);  // the planner's defaults: rim band 1 mm
  ASSERT_EQ(out.cycles.size(), 1u);
  const CycleRecord& c = out.cycles.front();
  EXPECT_TRUE(c.corrected) << "the low quadrant (0.9 mm) is corrected: " << c.plan.decision;
  EXPECT_NEAR(c.delta_h, 0.0009, 1e-6) << "the delta h shown is the interior's, rims aside";
  EXPECT_NEAR(c.plan.rim_deviation, 0.0008, 1e-6);
  for (const auto& l : c.plan.layers) EXPECT_LE(l.z_ref, 0.002 + 1e-9);
  const auto [mean, peak] = cell.interior();
  EXPECT_LE(mean, 0.002 + 0.5 * kH) << "the cycle ends at most h/2 above its nominal top";
  EXPECT_LE(peak, 0.002 + kH + 1e-9) << "a track beside the low area adds at most one layer";
  EXPECT_GT(mean, 0.002 - 0.5 * kH) << "and not far below it";
}

TEST(FillTarget, WithThePapersStatisticsTheRimsOverfillTheCycle) {
  // The same part with rims counted (edge margin 0, as the runs): the planes climb to
  // the rims and the top ends a layer above its target. This is what the rim band prevents.
  HoledCell cell;
  BuildSpec spec = holedSpec();
  spec.planner.edge_margin = 0.0;
  spec.planner.top_fraction = 0.0;
  const BuildOutcome out = runBuild(spec, cell);
  ASSERT_EQ(out.cycles.size(), 1u);
  EXPECT_NEAR(out.cycles.front().delta_h, 0.0017, 1e-6);
  EXPECT_GT(cell.interior().first, 0.002 + 0.5 * kH);
}
