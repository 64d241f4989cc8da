// Seeds as a distribution (report/seed_stats.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "laam_correction/report/seed_stats.hpp"

TEST(SeedStats, MeanSampleSdMinMax) {
  const laam::SeedStats s = laam::seedStats({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(s.n, 8u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.sd, std::sqrt(32.0 / 7.0), 1e-12);  // n - 1
  EXPECT_EQ(s.min, 2);
  EXPECT_EQ(s.max, 9);
  EXPECT_EQ(laam::formatSeedStats(s, 1.0, 1), "5.0 ± 2.1 (2.0–9.0)");
  EXPECT_EQ(laam::seedStats({1.5e-7}).sd, 0.0);
  EXPECT_EQ(laam::formatSeedStats(laam::seedStats({1.5e-7}), 1e9, 1), "150.0 ± 0.0 (150.0–150.0)");
}

TEST(SeedStats, NoOrBadValuesAreAnError) {
  EXPECT_THROW(laam::seedStats({}), std::invalid_argument);
  EXPECT_THROW(laam::seedStats({1.0, std::nan("")}), std::invalid_argument);
}
