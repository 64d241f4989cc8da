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
