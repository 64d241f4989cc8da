#include <gtest/gtest.h>

#include <cmath>

#include <cmath>

#include "laam_correction/planner/zigzag.hpp"

using namespace laam;

TEST(Zigzag, AuthorsParametersGiveNearlyVerticalLinesOneMillimetreApart) {
  const ZigzagParams p{0.001, 1.0, 150};
  const auto grid = zigzagGrid(p, {0, 0}, {-0.0155, -0.0155}, {0.0155, 0.0155});
  EXPECT_TRUE(grid.covers_box);
  ASSERT_EQ(grid.lines.size(), 31u);  // k = -15 .. 15
  EXPECT_EQ(grid.lines.front().k, -15);
  EXPECT_EQ(grid.lines.back().k, 15);
  for (const auto& l : grid.lines) {
    const Point2 d = (l.b - l.a).normalized();
    EXPECT_NEAR(std::atan2(d.y(), d.x()), std::atan2(1.0, 0.001), 1e-9);
    EXPECT_NEAR(l.a.y(), -0.0155, 1e-12);  // clipped to the box
    EXPECT_NEAR(l.b.y(), 0.0155, 1e-12);
    // Through the anchor point (k dx, 0).
    const double t = -l.a.y() / d.y();
    EXPECT_NEAR(l.a.x() + t * d.x(), l.k * 0.001, 1e-12);
  }
}

TEST(Zigzag, EqualDxDyIsFortyFiveDegreesWithSpacingDxSin45) {
  const auto grid = zigzagGrid({0.002, 0.002, 40}, {0, 0}, {-0.01, -0.01}, {0.01, 0.01});
  ASSERT_GE(grid.lines.size(), 2u);
  EXPECT_TRUE(grid.covers_box);
  const Point2 d = (grid.lines[0].b - grid.lines[0].a).normalized();
  EXPECT_NEAR(d.x(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(d.y(), std::sqrt(0.5), 1e-12);
  const Point2 n(-d.y(), d.x());
  const double spacing = std::abs(n.dot(grid.lines[1].a - grid.lines[0].a));
  EXPECT_NEAR(spacing, 0.002 * std::sqrt(0.5), 1e-12);
  // 45 degree lines over a 20 mm box have x-intercepts over -20..20 mm, 2 mm apart: k = -10..10,
  // and the two outermost only touch a corner, so 19 lines cross the box.
  EXPECT_EQ(grid.lines.size(), 19u);
}

TEST(Zigzag, NegativeDySlopesTheOtherWay) {
  const auto grid = zigzagGrid({0.001, -0.001, 40}, {0, 0}, {-0.01, -0.01}, {0.01, 0.01});
  ASSERT_FALSE(grid.lines.empty());
  const Point2 d = grid.lines[0].b - grid.lines[0].a;
  EXPECT_GT(d.x(), 0);
  EXPECT_LT(d.y(), 0);
}

TEST(Zigzag, SmallGridReportsThatItDoesNotCoverTheBox) {
  const auto grid = zigzagGrid({0.001, 1.0, 10}, {0, 0}, {-0.015, -0.015}, {0.015, 0.015});
  EXPECT_FALSE(grid.covers_box);
  EXPECT_EQ(grid.lines.size(), 21u);
}

TEST(Zigzag, BadParametersAreRejected) {
  EXPECT_THROW(zigzagGrid({0.0, 1.0, 10}, {0, 0}, {0, 0}, {1, 1}), std::invalid_argument);
  EXPECT_THROW(zigzagGrid({0.001, 0.0, 10}, {0, 0}, {0, 0}, {1, 1}), std::invalid_argument);
  EXPECT_THROW(zigzagGrid({0.001, 1.0, -1}, {0, 0}, {0, 0}, {1, 1}), std::invalid_argument);
  EXPECT_THROW(zigzagGrid({0.001, NAN, 10}, {0, 0}, {0, 0}, {1, 1}), std::invalid_argument);
}
