#include <gtest/gtest.h>

#include <limits>

#include "laam_correction/planner/deposition_region.hpp"
#include "test_helpers.hpp"

using namespace laam;
using laam_test::square;

namespace {
const PolygonWithHoles kSection = makeRectangle(0, 0, 30, 30);  // unit-free geometry: numbers as mm
}

TEST(DepositionRegion, HullInsideBecomesAHole) {
  const auto region = depositionRegion(kSection, {square(0, 0, 10)});
  ASSERT_EQ(region.size(), 1u);
  EXPECT_EQ(region[0].holes.size(), 1u);
  EXPECT_DOUBLE_EQ(area(region), 900.0 - 100.0);
  EXPECT_GT(signedArea(region[0].outer), 0);
  EXPECT_LT(signedArea(region[0].holes[0]), 0);
}

TEST(DepositionRegion, HullCrossingTheBoundaryCutsANotch) {
  const auto region = depositionRegion(kSection, {square(15, 0, 10)});
  ASSERT_EQ(region.size(), 1u);
  EXPECT_TRUE(region[0].holes.empty());
  EXPECT_DOUBLE_EQ(area(region), 900.0 - 50.0);
  EXPECT_EQ(region[0].outer.vertices.size(), 8u);
}

TEST(DepositionRegion, HullTouchingTheBoundaryFromInside) {
  // Shares the segment x = 15, |y| <= 5 with the cross-section.
  const auto region = depositionRegion(kSection, {square(10, 0, 10)});
  ASSERT_EQ(region.size(), 1u);
  EXPECT_TRUE(region[0].holes.empty());
  EXPECT_DOUBLE_EQ(area(region), 800.0);
  // A hull touching the boundary at one corner only stays a hole.
  const Ring diamond{{{15, 0}, {10, 5}, {5, 0}, {10, -5}}};
  const auto r2 = depositionRegion(kSection, {diamond});
  EXPECT_DOUBLE_EQ(area(r2), 900.0 - 50.0);
}

TEST(DepositionRegion, OverlappingHullsAreUnitedFirst) {
  const auto region = depositionRegion(kSection, {square(-2, 0, 8), square(2, 0, 8)});
  ASSERT_EQ(region.size(), 1u);
  EXPECT_EQ(region[0].holes.size(), 1u);
  EXPECT_DOUBLE_EQ(area(region), 900.0 - 12 * 8);
}

TEST(DepositionRegion, HullsOutsideOrCoveringEverything) {
  EXPECT_DOUBLE_EQ(area(depositionRegion(kSection, {square(100, 100, 5)})), 900.0);
  EXPECT_TRUE(depositionRegion(kSection, {square(0, 0, 40)}).empty());
  // A hull splitting the section in two leaves two polygons.
  const Ring band{{{-1, -20}, {1, -20}, {1, 20}, {-1, 20}}};
  const auto halves = depositionRegion(kSection, {band});
  EXPECT_EQ(halves.size(), 2u);
  EXPECT_DOUBLE_EQ(area(halves), 900.0 - 60.0);
}

TEST(DepositionRegion, CrossSectionWithAThroughHole) {
  PolygonWithHoles section = kSection;
  section.holes.push_back(square(-10, -10, 4));
  const auto region = depositionRegion(section, {square(10, 10, 4)});
  EXPECT_DOUBLE_EQ(area(region), 900.0 - 16 - 16);
  ASSERT_EQ(region.size(), 1u);
  EXPECT_EQ(region[0].holes.size(), 2u);
  // Degenerate hulls (fewer than 3 vertices) are ignored, not fatal.
  EXPECT_DOUBLE_EQ(area(depositionRegion(kSection, {Ring{{{0, 0}, {1, 1}}}})), 900.0);
}

TEST(DepositionRegion, ClockwiseInputIsAccepted) {
  PolygonWithHoles cw = kSection;
  std::reverse(cw.outer.vertices.begin(), cw.outer.vertices.end());
  Ring hull = square(0, 0, 10);
  std::reverse(hull.vertices.begin(), hull.vertices.end());
  EXPECT_DOUBLE_EQ(area(depositionRegion(cw, {hull})), 800.0);
}

TEST(DepositionRegion, InvalidCrossSectionsAreRejectedWithAReason) {
  PolygonWithHoles bowtie{Ring{{{0, 0}, {10, 10}, {10, 0}, {0, 10}}}, {}};
  EXPECT_THROW(validatePolygon(bowtie), InvalidPolygon);
  EXPECT_THROW(validatePolygon(PolygonWithHoles{Ring{{{0, 0}, {1, 0}}}, {}}), InvalidPolygon);
  PolygonWithHoles nan = kSection;
  nan.outer.vertices[1].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validatePolygon(nan), InvalidPolygon);
  PolygonWithHoles hole_outside = kSection;
  hole_outside.holes.push_back(square(40, 0, 4));
  EXPECT_THROW(validatePolygon(hole_outside), InvalidPolygon);
  PolygonWithHoles overlapping = kSection;
  overlapping.holes.push_back(square(0, 0, 4));
  overlapping.holes.push_back(square(1, 0, 4));
  EXPECT_THROW(validatePolygon(overlapping), InvalidPolygon);
  PolygonWithHoles flat{Ring{{{0, 0}, {1, 0}, {2, 0}}}, {}};
  EXPECT_THROW(validatePolygon(flat), InvalidPolygon);
  try {
    validatePolygon(bowtie);
  } catch (const InvalidPolygon& e) {
    EXPECT_NE(std::string(e.what()).find("not simple"), std::string::npos);
  }
  EXPECT_THROW(depositionRegion(bowtie, std::vector<Ring>{}), InvalidPolygon);
}

TEST(DepositionRegion, DentsOfARingShapedBulgeAreGivenBack) {
  // A bulge rim covering the whole section with a low 20 x 20 centre, and a small bulge
  // standing inside that centre: the centre is deposited on, the small bulge is not.
  const BulgeShape rim{square(0, 0, 32), {square(0, 0, 20)}};
  const BulgeShape island{square(5, 5, 2), {}};
  const auto region = depositionRegion(kSection, std::vector<BulgeShape>{rim, island});
  EXPECT_DOUBLE_EQ(area(region), 400.0 - 4.0);
  ASSERT_EQ(region.size(), 1u);
  EXPECT_EQ(region[0].holes.size(), 1u);
  EXPECT_EQ(laam_test::regionSide(region, {0, 0}), laam_test::Side::Inside);
  EXPECT_EQ(laam_test::regionSide(region, {5, 5}), laam_test::Side::Outside);
  EXPECT_EQ(laam_test::regionSide(region, {12, 12}), laam_test::Side::Outside);
}
