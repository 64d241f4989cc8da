// Unmeasured cells: every place outside them has a scan point within the distance, and a gap
// in the scan wider than the distance is found.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "laam_correction/geometry/scan_coverage.hpp"

using namespace laam;

namespace {

bool inRect(const Ring& r, const Point2& p) {
  Point2 lo = r.vertices.front(), hi = lo;
  for (const auto& v : r.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return p.x() >= lo.x() && p.x() <= hi.x() && p.y() >= lo.y() && p.y() <= hi.y();
}

double cellArea(const std::vector<Ring>& cells) {
  double a = 0.0;
  for (const Ring& r : cells) a += signedArea(r);
  return a;
}

}  // namespace

TEST(ScanCoverage, FindsAGapAndClearsEveryOtherPlace) {
  // A 20 x 20 mm patch sampled every 0.3 mm, with no point in the disc of radius 4 mm at (3, 2) mm.
  Cloud cloud;
  for (double x = -0.010; x <= 0.010; x += 0.0003)
    for (double y = -0.010; y <= 0.010; y += 0.0003)
      if (std::hypot(x - 0.003, y - 0.002) > 0.004) cloud.push_back(pcl::PointXYZ(x, y, 0.001f * x));
  const double d = 0.001;
  const auto cells = unmeasuredCells(cloud, {-0.012, -0.012}, {0.012, 0.012}, d);
  ASSERT_FALSE(cells.empty());
  for (const Ring& r : cells) EXPECT_GT(signedArea(r), 0.0) << "rings are CCW";
  // The disc less a band of about d is unmeasured: pi (4 - 1)^2 mm^2 at least.
  EXPECT_GT(cellArea(cells), kPi * 0.003 * 0.003);
  // Every random place outside the cells has a point within d (brute force).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.012, 0.012);
  int outside = 0;
  for (int i = 0; i < 3000; ++i) {
    const Point2 p(u(rng), u(rng));
    bool covered = false;
    for (const Ring& r : cells) covered |= inRect(r, p);
    if (covered) continue;
    ++outside;
    double best = 1e9;
    for (const auto& q : cloud.points) best = std::min(best, std::hypot(q.x - p.x(), q.y - p.y()));
    EXPECT_LE(best, d) << "place " << p.transpose() << " is not in a cell yet has no point within d";
  }
  EXPECT_GT(outside, 1000);
  // The disc's centre and the box's margin beyond the patch are unmeasured.
  bool centre = false, corner = false;
  for (const Ring& r : cells) {
    centre |= inRect(r, {0.003, 0.002});
    corner |= inRect(r, {0.0118, 0.0118});
  }
  EXPECT_TRUE(centre);
  EXPECT_TRUE(corner);
}

TEST(ScanCoverage, DenseScanLeavesNothingAndEmptyScanEverything) {
  Cloud cloud;
  for (double x = -0.005; x <= 0.005; x += 0.0003)
    for (double y = -0.005; y <= 0.005; y += 0.0003) cloud.push_back(pcl::PointXYZ(x, y, 0.0f));
  EXPECT_TRUE(unmeasuredCells(cloud, {-0.004, -0.004}, {0.004, 0.004}, 0.001).empty());
  Cloud none;
  none.push_back(pcl::PointXYZ(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f));
  const auto all = unmeasuredCells(none, {-0.004, -0.004}, {0.004, 0.004}, 0.001);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_NEAR(cellArea(all), 0.008 * 0.008, 1e-12);
}

TEST(ScanCoverage, RejectsBadDistances) {
  Cloud cloud;
  cloud.push_back(pcl::PointXYZ(0, 0, 0));
  EXPECT_THROW(unmeasuredCells(cloud, {0, 0}, {1e-3, 1e-3}, 0.0), std::invalid_argument);
  EXPECT_THROW(unmeasuredCells(cloud, {0, 0}, {1e-3, 1e-3}, std::nan("")), std::invalid_argument);
  EXPECT_THROW(unmeasuredCells(cloud, {0, 0}, {1e-3, 1e-3}, 0.001, 0.002), std::invalid_argument);
}
