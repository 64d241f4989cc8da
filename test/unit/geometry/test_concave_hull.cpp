#include <gtest/gtest.h>

#include "laam_correction/geometry/concave_hull.hpp"
#include "test_helpers.hpp"

using namespace laam;
using laam_test::Side;

namespace {

// Grid points 1 mm apart forming an L: the 10 x 10 square [0, 9] mm minus the points with
// x >= 5 and y >= 5. Its outline is (0,0) (9,0) (9,4) (4,4) (4,9) (0,9): area 81 - 25 = 56 mm^2.
std::vector<Point2> lShape() {
  std::vector<Point2> pts;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      if (!(i >= 5 && j >= 5)) pts.emplace_back(i * 1e-3, j * 1e-3);
  return pts;
}

bool isSimple(const Ring& r) {
  const auto& v = r.vertices;
  const std::size_t n = v.size();
  auto cross = [](const Point2& a, const Point2& b, const Point2& c) {
    return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  };
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;
      const Point2 &a = v[i], &b = v[(i + 1) % n], &c = v[j], &d = v[(j + 1) % n];
      const double d1 = cross(a, b, c), d2 = cross(a, b, d), d3 = cross(c, d, a), d4 = cross(c, d, b);
      if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return false;
    }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (v[i] == v[j]) return false;
  return true;
}

}  // namespace

TEST(ConcaveHull, LargeToleranceGivesTheConvexHull) {
  const auto hull = concaveHull(lShape(), 0.1);
  ASSERT_EQ(hull.status, HullStatus::Ok);
  EXPECT_EQ(hull.removed_triangles, 0);
  // Convex hull of the L: the square minus the triangle (9,4) (9,9)... i.e. cut by (9,4)-(4,9).
  EXPECT_NEAR(signedArea(hull.ring) * 1e6, 81.0 - 12.5, 1e-9);
}

TEST(ConcaveHull, SmallToleranceRecoversTheConcavity) {
  // Below sqrt(2) mm even the grid diagonals go: the exact L outline.
  const auto hull = concaveHull(lShape(), 0.0012);
  ASSERT_EQ(hull.status, HullStatus::Ok);
  EXPECT_GT(hull.removed_triangles, 0);
  EXPECT_NEAR(signedArea(hull.ring) * 1e6, 56.0, 1e-9);
  EXPECT_GT(signedArea(hull.ring), 0.0) << "counter-clockwise";
  EXPECT_TRUE(isSimple(hull.ring));
  // The inner corner of the L is a hull vertex.
  EXPECT_NE(std::find(hull.ring.vertices.begin(), hull.ring.vertices.end(), Point2(4e-3, 4e-3)),
            hull.ring.vertices.end());
  // At 1.5 mm the corner triangle (5,4) (4,5) (4,4) stays: its outer edge is sqrt(2) < 1.5 mm.
  const auto coarse = concaveHull(lShape(), 0.0015);
  EXPECT_NEAR(signedArea(coarse.ring) * 1e6, 56.5, 1e-9);
  EXPECT_EQ(std::find(coarse.ring.vertices.begin(), coarse.ring.vertices.end(), Point2(4e-3, 4e-3)),
            coarse.ring.vertices.end());
}

TEST(ConcaveHull, SmallerDeltaNeverLoosensTheHull_Fig9) {
  const auto pts = lShape();
  double previous = 1e9;
  for (double delta_mm : {10.0, 8.0, 4.0, 2.0, 1.5, 1.2}) {
    const auto hull = concaveHull(pts, delta_mm * 1e-3);
    ASSERT_EQ(hull.status, HullStatus::Ok);
    const double a = signedArea(hull.ring);
    EXPECT_LE(a, previous + 1e-15) << "delta " << delta_mm << " mm";
    previous = a;
  }
  // The notch's long convex-hull edge is 7.07 mm: delta 8 keeps it, delta 4 carves into it.
  EXPECT_NEAR(signedArea(concaveHull(pts, 0.008).ring) * 1e6, 68.5, 1e-9);
  EXPECT_LT(signedArea(concaveHull(pts, 0.004).ring) * 1e6, 68.5 - 1.0);
}

TEST(ConcaveHull, EveryInputPointIsInsideOrOnTheHull) {
  const auto pts = lShape();
  for (double delta : {0.0015, 0.004, 0.1}) {
    const auto hull = concaveHull(pts, delta);
    for (const auto& p : pts) EXPECT_NE(laam_test::ringSide(hull.ring, p, 1e-12), Side::Outside);
  }
}

TEST(ConcaveHull, DegenerateInputsHaveDefinedResults) {
  EXPECT_EQ(concaveHull({}, 0.004).status, HullStatus::TooFewPoints);
  EXPECT_EQ(concaveHull({{0, 0}, {1e-3, 0}}, 0.004).status, HullStatus::TooFewPoints);
  // Duplicates are merged first: five copies of two points are still two points.
  std::vector<Point2> dup;
  for (int i = 0; i < 5; ++i) {
    dup.emplace_back(0, 0);
    dup.emplace_back(1e-3, 1e-3);
  }
  const auto d = concaveHull(dup, 0.004);
  EXPECT_EQ(d.status, HullStatus::TooFewPoints);
  EXPECT_TRUE(d.ring.vertices.empty());
  const auto c = concaveHull({{2e-3, 2e-3}, {0, 0}, {1e-3, 1e-3}, {3e-3, 3e-3}}, 0.004);
  EXPECT_EQ(c.status, HullStatus::Collinear);
  ASSERT_EQ(c.ring.vertices.size(), 2u);
  EXPECT_EQ(c.ring.vertices[0], Point2(0, 0));
  EXPECT_EQ(c.ring.vertices[1], Point2(3e-3, 3e-3));
  // Duplicates of a triangle still give the triangle.
  const auto t = concaveHull({{0, 0}, {0, 0}, {1e-3, 0}, {0, 1e-3}, {1e-3, 0}}, 0.004);
  ASSERT_EQ(t.status, HullStatus::Ok);
  EXPECT_EQ(t.ring.vertices.size(), 3u);
  EXPECT_THROW(concaveHull(lShape(), 0.0), std::invalid_argument);
}
