// TwinFollower: deposition from a sampled TCP path and separately arriving laser events.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "laam_correction/twin/twin_follower.hpp"
#include "twin_test_params.hpp"

using namespace laam;

namespace {

DepositionParams quiet() { return laam_test::quietDeposition(); }

std::unique_ptr<DepositionTwin> makeTwin() {
  return std::make_unique<DepositionTwin>(makeHeightGrid(-0.01, 0.03, -0.01, 0.01, 1e-4), quiet());
}

// TCP along +x at 20 mm/s from x = 0 at t = 0.
Point3 along(double t) { return Point3(0.02 * t, 0.0, 0.0); }

double maxAbsDiff(const HeightGrid& a, const HeightGrid& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.z.size(); ++i) d = std::max(d, double(std::abs(a.z[i] - b.z[i])));
  return d;
}

}  // namespace

TEST(TwinFollower, SplitsSampleIntervalsAtLaserEvents) {
  // Samples every 20 ms (the EGM rate); the laser is on from 0.105 s to 0.905 s, inside intervals.
  auto followed = makeTwin(), direct = makeTwin();
  TwinFollower f(followed.get(), 0.1);
  f.laserEvent(0.105, true);
  f.laserEvent(0.905, false);
  for (int k = 0; k <= 60; ++k) EXPECT_EQ(f.sample(0.02 * k, along(0.02 * k)), TwinFollower::Sample::Accepted);
  direct->depositMove(along(0.105), along(0.905), 0.105, 0.905);
  const double expected = nominalDepositionRate(quiet()) * 0.8;
  EXPECT_NEAR(followed->depositedVolume(), expected, 1e-3 * expected);
  EXPECT_NEAR(direct->depositedVolume(), expected, 1e-3 * expected);
  EXPECT_LT(maxAbsDiff(followed->map(), direct->map()), 2e-6);  // m
  EXPECT_EQ(f.longGaps(), 0);
  EXPECT_EQ(f.lateEvents(), 0);
}

TEST(TwinFollower, EventArrivingAfterItsSampleStillActs) {
  // The laser-off event for 0.505 s arrives after the sample at 0.52 s (another callback thread),
  // but before the next one: one sample of latency keeps it exact.
  auto twin = makeTwin();
  TwinFollower f(twin.get(), 0.1);
  f.laserEvent(0.0, true);
  for (int k = 0; k <= 26; ++k) f.sample(0.02 * k, along(0.02 * k));
  f.laserEvent(0.505, false);
  for (int k = 27; k <= 60; ++k) f.sample(0.02 * k, along(0.02 * k));
  const double expected = nominalDepositionRate(quiet()) * 0.505;
  EXPECT_NEAR(twin->depositedVolume(), expected, 1e-3 * expected);
  EXPECT_EQ(f.lateEvents(), 0);
  EXPECT_FALSE(f.laserOnAt(0.6));
}

TEST(TwinFollower, LateEventSetsTheStateFromThenOn) {
  auto twin = makeTwin();
  TwinFollower f(twin.get(), 0.1);
  f.laserEvent(0.0, true);
  for (int k = 0; k <= 30; ++k) f.sample(0.02 * k, along(0.02 * k));  // deposited up to 0.58 s
  f.laserEvent(0.2, false);                                           // far too late
  EXPECT_EQ(f.lateEvents(), 1);
  const double before = twin->depositedVolume();
  for (int k = 31; k <= 40; ++k) f.sample(0.02 * k, along(0.02 * k));
  EXPECT_NEAR(twin->depositedVolume(), before, 1e-15);  // off from then on
}

TEST(TwinFollower, OutOfOrderEventsAreSorted) {
  auto a = makeTwin(), b = makeTwin();
  TwinFollower fa(a.get(), 0.1), fb(b.get(), 0.1);
  fa.laserEvent(0.1, true);
  fa.laserEvent(0.3, false);
  fa.laserEvent(0.5, true);
  fa.laserEvent(0.7, false);
  fb.laserEvent(0.7, false);
  fb.laserEvent(0.3, false);
  fb.laserEvent(0.5, true);
  fb.laserEvent(0.1, true);
  for (int k = 0; k <= 50; ++k) {
    fa.sample(0.02 * k, along(0.02 * k));
    fb.sample(0.02 * k, along(0.02 * k));
  }
  const double expected = nominalDepositionRate(quiet()) * 0.4;
  EXPECT_NEAR(a->depositedVolume(), expected, 1e-3 * expected);
  EXPECT_NEAR(b->depositedVolume(), expected, 1e-3 * expected);
  EXPECT_LT(maxAbsDiff(a->map(), b->map()), 1e-9);
}

TEST(TwinFollower, LongGapWithLaserOnIsCounted) {
  auto twin = makeTwin();
  TwinFollower f(twin.get(), 0.1);
  f.laserEvent(0.0, true);
  f.sample(0.0, along(0.0));
  f.sample(0.02, along(0.02));
  f.sample(0.52, along(0.52));  // 0.5 s without a sample
  f.sample(0.54, along(0.54));
  EXPECT_EQ(f.longGaps(), 1);
  EXPECT_NEAR(f.longestGap(), 0.5, 1e-9);
  // A long gap with the laser off is not a problem.
  TwinFollower g(twin.get(), 0.1);
  g.sample(0.0, along(0.0));
  g.sample(1.0, along(1.0));
  g.sample(1.02, along(1.02));
  EXPECT_EQ(g.longGaps(), 0);
}

TEST(TwinFollower, TimeJumpBackRestarts) {
  auto twin = makeTwin();
  TwinFollower f(twin.get(), 0.1);
  f.laserEvent(10.0, true);
  for (int k = 0; k <= 10; ++k) f.sample(10.0 + 0.02 * k, along(0.02 * k));
  EXPECT_EQ(f.sample(10.2, along(0.2)), TwinFollower::Sample::Ignored);
  const double before = twin->depositedVolume();
  EXPECT_GT(before, 0.0);
  EXPECT_EQ(f.sample(1.0, along(0.0)), TwinFollower::Sample::TimeJumpedBack);
  // Events of the old timeline are gone: the laser is off after the restart.
  EXPECT_FALSE(f.laserOnAt(1.5));
  for (int k = 1; k <= 10; ++k) f.sample(1.0 + 0.02 * k, along(0.02 * k));
  EXPECT_NEAR(twin->depositedVolume(), before, 1e-15);
}

TEST(TwinFollower, FlushDepositsTheLastInterval) {
  auto twin = makeTwin();
  TwinFollower f(twin.get(), 0.1);
  f.laserEvent(0.0, true);
  f.sample(0.0, along(0.0));
  f.sample(0.02, along(0.02));
  EXPECT_EQ(twin->depositedVolume(), 0.0);  // pending until the next sample
  f.flush();
  const double expected = nominalDepositionRate(quiet()) * 0.02;
  EXPECT_NEAR(twin->depositedVolume(), expected, 1e-3 * expected);
}

TEST(TwinFollower, RejectsBadArguments) {
  auto twin = makeTwin();
  EXPECT_THROW(TwinFollower(nullptr, 0.1), std::invalid_argument);
  EXPECT_THROW(TwinFollower(twin.get(), 0.0), std::invalid_argument);
}
