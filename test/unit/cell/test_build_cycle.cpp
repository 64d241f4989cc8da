#include <gtest/gtest.h>

#include <cmath>

#include "laam_correction/cell/build_cycle.hpp"

using namespace laam;

// Paper's block: H_n = 4 mm (8 layers of h = 0.5 mm), 16 mm in all.
TEST(BuildCycle, PartTooLowGetsMoreLayers) {
  const CycleUpdate u = nextCycle(1, 0.004, 0.0037, 0.0005, 0.016);
  EXPECT_NEAR(u.height_error, 0.0003, 1e-12);
  EXPECT_NEAR(u.target, 0.008, 1e-12);
  EXPECT_EQ(u.next_layers, 9);  // 4.3 mm / 0.5 mm = 8.6 -> 9
}

TEST(BuildCycle, PartTooHighGetsFewerLayersButNeverNegative) {
  const CycleUpdate u = nextCycle(1, 0.004, 0.005, 0.0005, 0.016);
  EXPECT_NEAR(u.height_error, -0.001, 1e-12);
  EXPECT_EQ(u.next_layers, 6);
  EXPECT_EQ(nextCycle(1, 0.004, 0.009, 0.0005, 0.016).next_layers, 0);
}

TEST(BuildCycle, OnTargetKeepsTheNominalCountAndTheLastCycleStopsAtTheTotal) {
  EXPECT_EQ(nextCycle(2, 0.004, 0.008, 0.0005, 0.016).next_layers, 8);
  const CycleUpdate last = nextCycle(3, 0.004, 0.0122, 0.0005, 0.016);
  EXPECT_NEAR(last.target, 0.016, 1e-12);
  EXPECT_EQ(last.next_layers, 8);  // 3.8 / 0.5 = 7.6 -> 8
  EXPECT_EQ(nextCycle(4, 0.004, 0.016, 0.0005, 0.016).next_layers, 0);
}

TEST(BuildCycle, HalfALayerRoundsUp) {
  // In millimetres so that 3.5 is exact in binary floating point.
  EXPECT_EQ(nextCycle(1, 4.0, 6.25, 0.5, 16.0).next_layers, 4);  // 3.5 -> 4
  EXPECT_EQ(nextCycle(1, 4.0, 6.30, 0.5, 16.0).next_layers, 3);  // 3.4 -> 3
}

TEST(BuildCycle, InvalidArguments) {
  EXPECT_THROW(nextCycle(1, 0.004, 0.004, 0.0, 0.016), std::invalid_argument);
  EXPECT_THROW(nextCycle(1, 0.0, 0.004, 0.0005, 0.016), std::invalid_argument);
  EXPECT_THROW(nextCycle(0, 0.004, 0.004, 0.0005, 0.016), std::invalid_argument);
  EXPECT_THROW(nextCycle(1, 0.004, NAN, 0.0005, 0.016), std::invalid_argument);
}

TEST(BuildCycle, AnOvershootAimsAtTheNextTargetAboveInsteadOfEndingTheBuild) {
  // Cycle 1 of the 16 mm block ended at 8.7 mm (a large correction): cycle 2's target (8 mm) is
  // already passed; n_2 = 0 would end the build at 8.7 mm.
  EXPECT_EQ(laam::nextCycle(1, 0.004, 0.0087, 0.0005, 0.016).next_layers, 0);
  const laam::CycleUpdate u = laam::nextCycleSkippingReached(1, 0.004, 0.0087, 0.0005, 0.016);
  EXPECT_NEAR(u.target, 0.012, 1e-12);  // cycle 3's target
  EXPECT_EQ(u.next_layers, 7);          // (12 - 8.7) / 0.5 = 6.6 -> 7
  EXPECT_NEAR(u.height_error, 0.004 - 0.0087, 1e-12);
  // At the part's height nothing more is added.
  EXPECT_EQ(laam::nextCycleSkippingReached(4, 0.004, 0.0161, 0.0005, 0.016).next_layers, 0);
  // Above the last target but still a layer short of the top: finish to the top.
  EXPECT_EQ(laam::nextCycleSkippingReached(3, 0.004, 0.0152, 0.0005, 0.016).next_layers, 2);
}
