#include <gtest/gtest.h>

#include <limits>

#include "laam_correction/geometry/cloud_filter.hpp"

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
