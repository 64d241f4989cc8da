#include <gtest/gtest.h>

#include "laam_correction/planner/reference_slice.hpp"

using namespace laam;

TEST(ReferenceSlice, KeepsPointsStrictlyAboveThePlaneProjected) {
  Cloud c;
  c.push_back({0.001f, 0.002f, 0.0010f});
  c.push_back({0.003f, 0.004f, 0.0005f});  // on the plane: not above
  c.push_back({0.005f, 0.006f, 0.0002f});
  c.push_back({0.007f, 0.008f, 0.0020f});
  const auto above = sliceAbove(c, static_cast<double>(0.0005f));
  ASSERT_EQ(above.size(), 2u);
  EXPECT_NEAR(above[0].x(), 0.001, 1e-9);
  EXPECT_NEAR(above[0].y(), 0.002, 1e-9);
  EXPECT_NEAR(above[1].x(), 0.007, 1e-9);
  EXPECT_TRUE(sliceAbove(c, 1.0).empty());
  EXPECT_EQ(sliceAbove(c, -1.0).size(), 4u);
}
