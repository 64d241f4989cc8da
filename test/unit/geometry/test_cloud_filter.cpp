#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "laam_correction/geometry/cloud_filter.hpp"
#include "laam_correction/twin/synthetic_surface.hpp"

using namespace laam;

TEST(CloudFilter, NonFinitePointsAreDroppedAndCounted) {
  Cloud c;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  c.push_back({0.f, 0.f, 0.f});
  c.push_back({nan, 0.f, 0.f});
  c.push_back({0.f, inf, 0.f});
  c.push_back({0.f, 0.f, -inf});
  c.push_back({1.f, 1.f, 1.f});
  std::size_t dropped = 0;
  Cloud::Ptr out = removeNonFinite(c, &dropped);
  EXPECT_EQ(dropped, 3u);
  ASSERT_EQ(out->size(), 2u);
  for (const auto& p : out->points) EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));

  FilterStats st;
  Cloud::Ptr f = filterCloud(c, FilterParams{0.0, 0, 2.0}, &st);
  EXPECT_EQ(st.input, 5u);
  EXPECT_EQ(st.non_finite, 3u);
  EXPECT_EQ(st.output, 2u);
}

TEST(CloudFilter, VoxelGridReturnsCentroidPerVoxel) {
  Cloud c;
  // Eight points in one 1 mm voxel around (0.5, 0.5, 0.5) mm and one point in another voxel.
  for (int i = 0; i < 8; ++i)
    c.push_back({0.0002f + 0.0006f * (i & 1), 0.0002f + 0.0006f * ((i >> 1) & 1), 0.0002f + 0.0006f * ((i >> 2) & 1)});
  c.push_back({0.0055f, 0.0005f, 0.0005f});
  Cloud::Ptr out = voxelDownsample(c, 0.001);
  ASSERT_EQ(out->size(), 2u);
  bool found = false;
  for (const auto& p : out->points)
    if (std::abs(p.x - 0.0005f) < 1e-7 && std::abs(p.y - 0.0005f) < 1e-7 && std::abs(p.z - 0.0005f) < 1e-7)
      found = true;
  EXPECT_TRUE(found) << "centroid of the eight points is (0.5, 0.5, 0.5) mm";
  EXPECT_THROW(voxelDownsample(c, 0.0), std::invalid_argument);
}

TEST(CloudFilter, StatisticalOutlierRemovalDropsIsolatedSpatter) {
  Cloud c;
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j) c.push_back({i * 0.0005f, j * 0.0005f, 0.f});
  c.push_back({0.007f, 0.007f, 0.01f});  // a spatter particle 10 mm above the surface
  std::size_t removed = 0;
  Cloud::Ptr out = removeOutliers(c, 20, 2.0, &removed);
  EXPECT_EQ(removed, 1u);
  for (const auto& p : out->points) EXPECT_LT(p.z, 0.001f);
}

TEST(CloudFilter, TinyCloudPassesOutlierRemovalUnchanged) {
  Cloud c;
  c.push_back({0.f, 0.f, 0.f});
  c.push_back({1.f, 0.f, 0.f});
  std::size_t removed = 7;
  EXPECT_EQ(removeOutliers(c, 20, 2.0, &removed)->size(), 2u);
  EXPECT_EQ(removed, 0u);
}

namespace {

// The benchmark's kind of part top (saddle, bulges, a dent, 20 um noise) with spatter above it
// and a few dropouts, so both filters have work to do.
Cloud noisyTop(int side, unsigned seed) {
  SyntheticSurfaceParams s;
  s.saddle = 0.0012;
  s.bumps = {{0.008, 0.006, 0.0009, 0.0025}, {-0.007, -0.008, 0.0007, 0.002}, {-0.006, 0.009, -0.0008, 0.003}};
  s.noise_sigma = 0.00002;
  s.points_x = s.points_y = side;
  s.seed = seed;
  Cloud c = *syntheticSurface(s);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.015f, 0.015f), h(0.0005f, 0.004f);
  for (int i = 0; i < 60; ++i) c.push_back({u(rng), u(rng), 0.0012f + h(rng)});  // spatter
  c.push_back({std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f});
  return c;
}

void expectSameClouds(const Cloud& a, const Cloud& b, float tol) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_NEAR(a[i].x, b[i].x, tol) << "point " << i;
    ASSERT_NEAR(a[i].y, b[i].y, tol) << "point " << i;
    ASSERT_NEAR(a[i].z, b[i].z, tol) << "point " << i;
  }
}

}  // namespace

TEST(CloudFilter, HashedVoxelGridMatchesPclVoxelGrid) {
  for (unsigned seed : {1u, 2u}) {
    const Cloud c = noisyTop(300, seed);
    std::size_t non_finite = 0;
    Cloud::Ptr ours = voxelDownsample(c, 0.0003, &non_finite);
    Cloud::Ptr pcl_ref = voxelDownsamplePcl(*removeNonFinite(c), 0.0003);
    EXPECT_EQ(non_finite, 1u);
    EXPECT_GT(ours->size(), 5000u);
    // Same voxels in the same order; centroids differ only by PCL's float sums (< 1 nm here).
    expectSameClouds(*ours, *pcl_ref, 1e-8f);
  }
  // Points exactly on voxel faces and at negative coordinates fall where PCL puts them.
  Cloud edges;
  for (int i = -20; i <= 20; ++i)
    for (int j = -3; j <= 3; ++j) edges.push_back({i * 0.0003f, j * 0.00015f, (i % 3) * 0.0003f});
  expectSameClouds(*voxelDownsample(edges, 0.0003), *voxelDownsamplePcl(edges, 0.0003), 1e-9f);
}

TEST(CloudFilter, VoxelGridRefusesAnExtentBeyondItsKeys) {
  Cloud c;
  c.push_back({0.f, 0.f, 0.f});
  c.push_back({1000.f, 0.f, 0.f});  // 1 km away (a unit error): 3.3 M voxels of 0.3 mm out
  EXPECT_THROW(voxelDownsample(c, 0.0003), std::invalid_argument);
  Cloud only_nan;
  only_nan.push_back({std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f});
  std::size_t bad = 0;
  EXPECT_TRUE(voxelDownsample(only_nan, 0.0003, &bad)->empty());
  EXPECT_EQ(bad, 1u);
}

TEST(CloudFilter, GridOutlierRemovalMatchesPclStatisticalOutlierRemoval) {
  for (unsigned seed : {1u, 2u, 3u}) {
    Cloud::Ptr down = voxelDownsample(noisyTop(300, seed), 0.0003);
    for (int k : {8, 20, 40}) {
      std::size_t removed = 0, removed_pcl = 0;
      Cloud::Ptr ours = removeOutliers(*down, k, 2.0, &removed);
      Cloud::Ptr ref = removeOutliersPcl(*down, k, 2.0, &removed_pcl);
      EXPECT_GT(removed, 0u) << "seed " << seed << " k " << k;
      // Exact k nearest neighbours as PCL's KD-tree finds them: the same points are kept.
      EXPECT_EQ(removed, removed_pcl) << "seed " << seed << " k " << k;
      expectSameClouds(*ours, *ref, 0.f);
    }
  }
}

TEST(CloudFilter, GridOutlierRemovalMatchesPclOnAVolumeAndOnASpreadOutCloud) {
  // A volume (not a 2.5-D top): the kNN square must grow through dense columns.
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0.f, 0.002f);
  Cloud blob;
  for (int i = 0; i < 3000; ++i) blob.push_back({g(rng), g(rng), g(rng)});
  std::size_t a = 0, b = 0;
  expectSameClouds(*removeOutliers(blob, 20, 1.0, &a), *removeOutliersPcl(blob, 20, 1.0, &b), 0.f);
  EXPECT_EQ(a, b);
  EXPECT_GT(a, 0u);
  // One point 50 m away: too spread out for the column grid (PCL's KD-tree does it), same answer.
  blob.push_back({50.f, 0.f, 0.f});
  expectSameClouds(*removeOutliers(blob, 20, 1.0, &a), *removeOutliersPcl(blob, 20, 1.0, &b), 0.f);
  EXPECT_EQ(a, b);
}
