// End-to-end on real scans by the paper's authors (../shared/data, see its README). The scans
// are in the robot base frame, so they are levelled from the data (plane fit, edges to x/y,
// centred, lowest point z = 0) rather than with the authors' hand-tuned rotations, whose
// order and sign conventions their notebook does not record.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <cstdlib>

#include "laam_correction/io/cloud_io.hpp"
#include "laam_correction/planner/correction_planner.hpp"
#include "test_helpers.hpp"

using namespace laam;
using laam_test::Side;

namespace {

std::string dataDir() {
  if (const char* env = std::getenv("LAAM_SHARED_DATA_DIR")) return env;
  return LAAM_SHARED_DATA_DIR;
}

bool inCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

bool present(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

struct Check {
  int laser_on_segments = 0;
  int samples = 0;
};

// Independent check of the plan: every laser-on segment, sampled densely, lies inside the
// layer's deposition region and outside every bulge hull (a bulge's dents count as outside
// it), and no point measured above the layer's reference plane lies under a laser-on segment.
Check checkPlan(const CorrectionPlan& plan) {
  Check c;
  for (const auto& layer : plan.layers) {
    for (const auto& s : layer.toolpath.segments) {
      if (!s.laser_on) continue;
      ++c.laser_on_segments;
      const int n = std::max(2, static_cast<int>((s.end - s.start).norm() / 0.0001));
      for (int i = 1; i < n; ++i) {
        const Point2 p = (s.start + (double(i) / n) * (s.end - s.start)).head<2>();
        ++c.samples;
        EXPECT_EQ(laam_test::regionSide(layer.region, p, 1e-12), Side::Inside)
            << "layer " << layer.index << " laser-on sample outside the region at " << p.transpose();
        for (const auto& cl : layer.clusters) {
          if (laam_test::ringSide(cl.hull.ring, p, 0.0) != Side::Inside) continue;
          bool in_dent = false;
          for (const auto& d : cl.dents) in_dent |= laam_test::ringSide(d, p, 0.0) == Side::Inside;
          EXPECT_TRUE(in_dent) << "layer " << layer.index << " laser-on inside bulge " << cl.id;
        }
      }
    }
  }
  return c;
}

void runScan(const std::string& name, double sx, double sy) {
  const std::string path = dataDir() + "/" + name;
  if (!present(path)) {
    if (inCi()) FAIL() << "real scan " << path << " is missing, and CI=true forbids skipping";
    GTEST_SKIP() << "real scan " << path << " not found (a checkout without ../shared; set LAAM_SHARED_DATA_DIR)";
  }
  Cloud::Ptr raw = loadCloud(path);
  ASSERT_GT(raw->size(), 10000u);
  Cloud::Ptr cloud = levelCloud(*raw);
  PolygonWithHoles section;
  if (sx > 0) {
    section = makeRectangle(0, 0, sx, sy);
  } else {
    // No nominal cross-section recorded: the rectangle fitted around the levelled part.
    float x0 = 1, x1 = -1, y0 = 1, y1 = -1;
    for (const auto& p : cloud->points) {
      x0 = std::min(x0, p.x);
      x1 = std::max(x1, p.x);
      y0 = std::min(y0, p.y);
      y1 = std::max(y1, p.y);
    }
    section = makeRectangle(0.5 * (x0 + x1), 0.5 * (y0 + y1), x1 - x0, y1 - y0);
  }
  const PlannerParams params;  // the paper's and the authors' values
  const CorrectionPlan plan = planCorrection(*cloud, section, params);
  EXPECT_GT(plan.points_inside, 1000u);
  EXPECT_GT(plan.delta_h, params.layer_height) << "this intermediate surface is rough by about +-1 mm";
  EXPECT_TRUE(plan.correct);
  ASSERT_FALSE(plan.layers.empty());
  EXPECT_EQ(static_cast<int>(plan.layers.size()), correctionLayerCount(plan.delta_h, params.layer_height));
  const Check c = checkPlan(plan);
  EXPECT_GT(c.laser_on_segments, 10);
  std::printf(
      "%s: %zu points, delta h %.3f mm, %zu correction layers, %d laser-on segments, %d samples checked, %.1f ms\n",
      name.c_str(), raw->size(), plan.delta_h * 1e3, plan.layers.size(), c.laser_on_segments, c.samples,
      plan.times.total * 1e3);
  // A higher plane has more of the surface below it to fill (up to clustering noise).
  for (std::size_t k = 1; k < plan.layers.size(); ++k)
    EXPECT_GE(plan.layers[k].region_area, plan.layers[k - 1].region_area - 0.05 * area(section));
}

}  // namespace

TEST(RealScan, AuthorsBlock30Seg) { runScan("30_seg.xyz", 0.030, 0.030); }
TEST(RealScan, Part22SegWithFittedRectangle) { runScan("22_seg.xyz", 0.0, 0.0); }
TEST(RealScan, PartH1SegWithFittedRectangle) { runScan("H1_seg.xyz", 0.0, 0.0); }

namespace {
// Share of the first correction layer's laser-on length (sampled every 0.1 mm) with no point of
// `cloud` within d in the plane; brute force, independent of the planner's grid.
double blindShare(const LayerPlan& layer, const Cloud& cloud, double d) {
  double total = 0.0, blind = 0.0;
  for (const auto& s : layer.toolpath.segments) {
    if (!s.laser_on) continue;
    const double len = (s.end - s.start).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / 0.0001)));
    for (int i = 0; i < n; ++i) {
      const Point2 p = (s.start + (i + 0.5) / n * (s.end - s.start)).head<2>();
      double best2 = 1e9;
      for (const auto& q : cloud.points)
        best2 = std::min(best2, double(q.x - p.x()) * (q.x - p.x()) + double(q.y - p.y()) * (q.y - p.y()));
      total += len / n;
      if (best2 > d * d) blind += len / n;
    }
  }
  return total > 0.0 ? blind / total : 0.0;
}
}  // namespace

// Issue 13.5: the authors' round part given a 30 x 30 mm square section. Without the check most
// of the first correction layer's laser-on length lies where the scan has no point within 1 mm
// (the corners, off the part); with it none does, and the plan says so.
TEST(RealScan, H1SegUnderA30mmSquareKeepsTheLaserOffUnmeasuredSurface) {
  const std::string path = dataDir() + "/H1_seg.xyz";
  if (!present(path)) {
    if (inCi()) FAIL() << "real scan " << path << " is missing, and CI=true forbids skipping";
    GTEST_SKIP() << "real scan " << path << " not found";
  }
  Cloud::Ptr cloud = levelCloud(*loadCloud(path));
  const PolygonWithHoles square = makeRectangle(0, 0, 0.030, 0.030);
  PlannerParams params;
  const Cloud::Ptr filtered = filterCloud(*cloud, params.filter);
  params.allow_unmeasured = true;  // the old behaviour
  const CorrectionPlan blind = planCorrection(*cloud, square, params);
  ASSERT_FALSE(blind.layers.empty());
  const double before = blindShare(blind.layers.front(), *filtered, 0.001);
  params.allow_unmeasured = false;  // the default
  const CorrectionPlan plan = planCorrection(*cloud, square, params);
  ASSERT_FALSE(plan.layers.empty());
  const double after = blindShare(plan.layers.front(), *filtered, 0.001);
  std::printf(
      "H1_seg under a 30 mm square: %.1f %% of layer 1's laser-on length unmeasured before, %.1f %% after; "
      "unmeasured area %.1f mm^2\n",
      100 * before, 100 * after, plan.unmeasured_area * 1e6);
  EXPECT_GT(before, 0.3);
  EXPECT_EQ(after, 0.0);
  EXPECT_GT(plan.unmeasured_area, 50e-6);
  bool warned = false;
  for (const auto& w : plan.warnings) warned |= w.find("kept off") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_GT(plan.layers.front().toolpath.laserOnLength(), 0.01) << "the measured part is still corrected";
}
