#include <gtest/gtest.h>

#include <cmath>

#include "laam_correction/planner/line_segmentation.hpp"
#include "test_helpers.hpp"

using namespace laam;
using laam_test::square;

namespace {

// Square [-15, 15]^2 with the square hole [-5, 5]^2 (the paper's Fig. 11 situation), in mm.
std::vector<PolygonWithHoles> squareWithHole() {
  PolygonWithHoles p;
  p.outer = square(0, 0, 30);
  p.holes.push_back(square(0, 0, 10));
  std::reverse(p.holes[0].vertices.begin(), p.holes[0].vertices.end());
  return {p};
}

struct Expect {
  double a, b;
  bool on;
};

void expectPieces(const std::vector<LinePiece>& got, const std::vector<Expect>& want, int axis) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_DOUBLE_EQ(got[i].a[axis], want[i].a) << "piece " << i;
    EXPECT_DOUBLE_EQ(got[i].b[axis], want[i].b) << "piece " << i;
    EXPECT_EQ(got[i].laser_on, want[i].on) << "piece " << i;
  }
}

}  // namespace

TEST(LineSegmentation, SquareWithSquareHole) {
  const auto pieces = segmentLine({-20, 0}, {20, 0}, squareWithHole());
  expectPieces(pieces, {{-20, -15, false}, {-15, -5, true}, {-5, 5, false}, {5, 15, true}, {15, 20, false}}, 0);
}

TEST(LineSegmentation, ReversedLineGivesReversedPieces) {
  const auto pieces = segmentLine({20, 0}, {-20, 0}, squareWithHole());
  expectPieces(pieces, {{20, 15, false}, {15, 5, true}, {5, -5, false}, {-5, -15, true}, {-15, -20, false}}, 0);
}

TEST(LineSegmentation, LineThroughVertices) {
  const std::vector<PolygonWithHoles> diamond = {PolygonWithHoles{Ring{{{0, -1}, {1, 0}, {0, 1}, {-1, 0}}}, {}}};
  // Touching the top vertex only: never inside.
  expectPieces(segmentLine({-3, 1}, {3, 1}, diamond), {{-3, 3, false}}, 0);
  // Through two opposite vertices.
  expectPieces(segmentLine({-3, 0}, {3, 0}, diamond), {{-3, -1, false}, {-1, 1, true}, {1, 3, false}}, 0);
  // Diagonal through the corners of the outer square and of the hole.
  const auto diag = segmentLine({-20, -20}, {20, 20}, squareWithHole());
  expectPieces(diag, {{-20, -15, false}, {-15, -5, true}, {-5, 5, false}, {5, 15, true}, {15, 20, false}}, 0);
}

TEST(LineSegmentation, LineCollinearWithAnEdgeStaysOff) {
  const std::vector<PolygonWithHoles> unit = {PolygonWithHoles{square(0.5, 0.5, 1), {}}};
  expectPieces(segmentLine({-1, 0}, {2, 0}, unit), {{-1, 2, false}}, 0);
  expectPieces(segmentLine({-1, 1}, {2, 1}, unit), {{-1, 2, false}}, 0);
  // Along the top edge of the hole: on inside the section, off along the hole's rim.
  expectPieces(segmentLine({-20, 5}, {20, 5}, squareWithHole()),
               {{-20, -15, false}, {-15, -5, true}, {-5, 5, false}, {5, 15, true}, {15, 20, false}}, 0);
}

TEST(LineSegmentation, ExactJustAboveTheHoleEdge) {
  // The next double above 5: the line misses the hole, so it is laser-on across the section.
  const double y = std::nextafter(5.0, 6.0);
  expectPieces(segmentLine({-20, y}, {20, y}, squareWithHole()), {{-20, -15, false}, {-15, 15, true}, {15, 20, false}},
               0);
  const double below = std::nextafter(5.0, 4.0);
  expectPieces(segmentLine({-20, below}, {20, below}, squareWithHole()),
               {{-20, -15, false}, {-15, -5, true}, {-5, 5, false}, {5, 15, true}, {15, 20, false}}, 0);
}

TEST(LineSegmentation, ObliqueLineAgainstAnIndependentCheck) {
  const auto region = squareWithHole();
  const Point2 a(-19.3, -17.1), b(18.7, 16.9);
  const auto pieces = segmentLine(a, b, region);
  ASSERT_GE(pieces.size(), 3u);
  EXPECT_EQ(pieces.front().a, a);
  EXPECT_EQ(pieces.back().b, b);
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    if (i > 0) EXPECT_EQ(pieces[i].a, pieces[i - 1].b);
    if (i > 0) EXPECT_NE(pieces[i].laser_on, pieces[i - 1].laser_on);
    for (double t : {0.1, 0.5, 0.9}) {
      const Point2 p = pieces[i].a + t * (pieces[i].b - pieces[i].a);
      const bool inside = laam_test::regionSide(region, p) == laam_test::Side::Inside;
      EXPECT_EQ(inside, pieces[i].laser_on) << "piece " << i << " t " << t;
    }
  }
}

TEST(LineSegmentation, EmptyRegionAndDegenerateLine) {
  expectPieces(segmentLine({0, 0}, {1, 0}, {}), {{0, 1, false}}, 0);
  EXPECT_TRUE(segmentLine({1, 1}, {1, 1}, squareWithHole()).empty());
  EXPECT_TRUE(strictlyInsideRegion({10, 0}, squareWithHole()));
  EXPECT_FALSE(strictlyInsideRegion({0, 0}, squareWithHole()));
  EXPECT_FALSE(strictlyInsideRegion({15, 0}, squareWithHole()));
  EXPECT_FALSE(strictlyInsideRegion({5, 0}, squareWithHole()));
}
