// The scan program over the part (scanPasses) and its parameter check.
#include <gtest/gtest.h>

#include "laam_correction/cell/scan_pass.hpp"

using namespace laam;

TEST(ScanPass, OnePassOverANarrowPart) {
  const ToolPath p = scanPasses(Point3(-0.015, -0.015, 0), Point3(0.015, 0.015, 0.016), 0.004, {});
  ASSERT_EQ(p.segments.size(), 1u);
  const auto& s = p.segments[0];
  EXPECT_DOUBLE_EQ(s.start.x(), 0.0);
  EXPECT_DOUBLE_EQ(s.start.y(), -0.015 - 0.008);
  EXPECT_DOUBLE_EQ(s.end.y(), 0.015 + 0.008);
  EXPECT_DOUBLE_EQ(s.start.z(), 0.004 + 0.095);
  EXPECT_DOUBLE_EQ(s.end.z(), 0.004 + 0.095);
  EXPECT_FALSE(s.laser_on);
  EXPECT_DOUBLE_EQ(s.speed, 0.02);
}

TEST(ScanPass, WidePartGetsAlternatingPassesSideBySide) {
  ScanPassParams params;
  params.width = 0.040;
  params.margin = 0.005;
  params.height = 0.1;
  params.speed = 0.03;
  const ToolPath p = scanPasses(Point3(0.0, 0.0, 0), Point3(0.090, 0.020, 0.01), 0.01, params);
  ASSERT_EQ(p.segments.size(), 3u);  // ceil(90 / 40)
  for (int k = 0; k < 3; ++k) {
    const auto& s = p.segments[k];
    EXPECT_NEAR(s.start.x(), (k + 0.5) * 0.030, 1e-12);
    EXPECT_DOUBLE_EQ(s.start.x(), s.end.x());
    EXPECT_DOUBLE_EQ(s.speed, 0.03);
    EXPECT_NEAR(s.start.z(), 0.11, 1e-12);
    if (k % 2 == 0) {
      EXPECT_DOUBLE_EQ(s.start.y(), -0.005);
      EXPECT_DOUBLE_EQ(s.end.y(), 0.025);
    } else {
      EXPECT_DOUBLE_EQ(s.start.y(), 0.025);
      EXPECT_DOUBLE_EQ(s.end.y(), -0.005);
    }
  }
}

TEST(ScanPass, ExactMultipleOfTheWidthNeedsNoExtraPass) {
  const ToolPath p = scanPasses(Point3(0.0, 0.0, 0), Point3(0.080, 0.01, 0), 0.0, {});
  EXPECT_EQ(p.segments.size(), 2u);
}

TEST(ScanPass, ParametersMustBePositive) {
  EXPECT_NO_THROW(validateScanPassParams({}));
  for (int k = 0; k < 3; ++k) {
    ScanPassParams p;
    (k == 0 ? p.width : k == 1 ? p.speed : p.height) = 0.0;
    try {
      validateScanPassParams(p);
      FAIL() << k;
    } catch (const std::invalid_argument& e) {
      EXPECT_STREQ(e.what(), "CellSupervisor: ~scan_width, ~scan_speed and ~scan_height must be > 0");
    }
  }
}
