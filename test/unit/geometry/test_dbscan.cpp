#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "laam_correction/geometry/dbscan.hpp"

using namespace laam;

TEST(Dbscan, CoreBorderAndNoiseOnALine) {
  // Points 1 mm apart; eps 1.1 mm, min_pts 3 (itself included).
  // x=0 has 2 neighbours (border), 1..3 have 3 (core), 4 has 2 (border), 10 is isolated (noise).
  std::vector<Point2> pts;
  for (double x : {0.0, 1.0, 2.0, 3.0, 4.0, 10.0}) pts.emplace_back(x * 1e-3, 0.0);
  const DbscanResult r = dbscan(pts, {0.0011, 3});
  EXPECT_EQ(r.cluster_count, 1);
  const std::vector<PointKind> kinds = {PointKind::Border, PointKind::Core,   PointKind::Core,
                                        PointKind::Core,   PointKind::Border, PointKind::Noise};
  EXPECT_EQ(r.kinds, kinds);
  EXPECT_EQ(r.labels, (std::vector<int>{0, 0, 0, 0, 0, DbscanResult::kNoise}));
  EXPECT_EQ(r.members(0).size(), 5u);
  EXPECT_EQ(r.members(0, true), (std::vector<int>{1, 2, 3}));
}

TEST(Dbscan, SharedBorderPointJoinsTheClusterThatIsFoundFirst) {
  // A = {0, .1, .2, .3} and B = {2.3, .., 2.6} are core (min_pts 4, eps 1.05); X = 1.3 reaches
  // both (distance 1.0) but has only 3 neighbours itself: a border point of the first cluster.
  std::vector<Point2> a, b;
  for (double x : {0.0, 0.1, 0.2, 0.3}) a.emplace_back(x * 1e-3, 0);
  for (double x : {2.3, 2.4, 2.5, 2.6}) b.emplace_back(x * 1e-3, 0);
  const Point2 x(1.3e-3, 0);
  std::vector<Point2> ab = a, ba = b;
  ab.insert(ab.end(), b.begin(), b.end());
  ab.push_back(x);
  ba.insert(ba.end(), a.begin(), a.end());
  ba.push_back(x);
  const DbscanResult r1 = dbscan(ab, {0.00105, 4});
  const DbscanResult r2 = dbscan(ba, {0.00105, 4});
  ASSERT_EQ(r1.cluster_count, 2);
  ASSERT_EQ(r2.cluster_count, 2);
  EXPECT_EQ(r1.kinds.back(), PointKind::Border);
  EXPECT_EQ(r1.labels.back(), r1.labels.front());  // joins A, found first
  EXPECT_EQ(r2.labels.back(), r2.labels.front());  // joins B, found first
  EXPECT_EQ(r1.labels.front(), 0);
}

TEST(Dbscan, ThreeBlobsPlusNoise) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 0.0005);
  std::vector<Point2> pts;
  const Point2 centres[3] = {{-0.01, -0.01}, {0.01, 0.0}, {-0.005, 0.012}};
  for (const auto& c : centres)
    for (int i = 0; i < 200; ++i) pts.emplace_back(c.x() + g(rng), c.y() + g(rng));
  const std::vector<Point2> noise = {{0.014, 0.014}, {-0.014, 0.003}, {0.0, -0.014}, {0.014, -0.012}};
  pts.insert(pts.end(), noise.begin(), noise.end());
  const DbscanResult r = dbscan(pts, {0.0008, 10});
  EXPECT_EQ(r.cluster_count, 3);
  for (int blob = 0; blob < 3; ++blob) {
    // Deterministic numbering: blob k holds the k-th first core point.
    int majority = r.labels[blob * 200 + 100];
    EXPECT_EQ(majority, blob);
    int same = 0;
    for (int i = 0; i < 200; ++i) same += r.labels[blob * 200 + i] == majority;
    EXPECT_GE(same, 190);
  }
  for (std::size_t i = 600; i < pts.size(); ++i) {
    EXPECT_EQ(r.labels[i], DbscanResult::kNoise);
    EXPECT_EQ(r.kinds[i], PointKind::Noise);
  }
  // Same input, same labels.
  EXPECT_EQ(dbscan(pts, {0.0008, 10}).labels, r.labels);
}

TEST(Dbscan, EmptyInputAndBadParameters) {
  EXPECT_EQ(dbscan({}, {0.001, 3}).cluster_count, 0);
  EXPECT_THROW(dbscan({{0, 0}}, {0.0, 3}), std::invalid_argument);
  EXPECT_THROW(dbscan({{0, 0}}, {0.001, 0}), std::invalid_argument);
}

TEST(Dbscan, GridAndKdTreeGiveTheSameLabels) {
  // A dense part-top-like patch with gaps and noise: the grid of eps cells serves it. The same
  // points plus one far away (too spread out for a dense grid: the KD-tree serves them) must get
  // the same labels and kinds, the far point being noise.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  std::vector<Point2> pts;
  while (pts.size() < 4000) {
    const Point2 p(u(rng), u(rng));
    if (std::abs(p.x()) > 0.001 || p.y() > 0.004) pts.push_back(p);  // a slot splits one blob
  }
  const DbscanParams params{0.0005, 8};
  const DbscanResult grid = dbscan(pts, params);
  std::vector<Point2> spread = pts;
  spread.emplace_back(100.0, 100.0);
  const DbscanResult tree = dbscan(spread, params);
  ASSERT_GT(grid.cluster_count, 1);
  EXPECT_EQ(tree.cluster_count, grid.cluster_count);
  EXPECT_EQ(std::vector<int>(tree.labels.begin(), tree.labels.end() - 1), grid.labels);
  EXPECT_EQ(std::vector<PointKind>(tree.kinds.begin(), tree.kinds.end() - 1), grid.kinds);
  EXPECT_EQ(tree.labels.back(), DbscanResult::kNoise);
  EXPECT_THROW(dbscan({{0, 0}, {std::nan(""), 0}}, params), std::invalid_argument);
}
