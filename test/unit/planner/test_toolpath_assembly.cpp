#include <gtest/gtest.h>

#include "laam_correction/planner/toolpath_assembly.hpp"
#include "test_helpers.hpp"

using namespace laam;

namespace {
ZigzagGrid verticalLines(std::initializer_list<double> xs, double y0, double y1) {
  ZigzagGrid g;
  int k = 0;
  for (double x : xs) g.lines.push_back({k++, {x, y0}, {x, y1}});
  g.covers_box = true;
  return g;
}
}  // namespace

TEST(ToolPathAssembly, ConsecutiveLinesAlternateAndTravelJoinsThem) {
  const std::vector<PolygonWithHoles> region = {makeRectangle(0, 0, 10, 10)};
  AssemblyParams ap;
  ap.z = 0.004;
  ap.layer = 3;
  ap.print_speed = 0.02;
  ap.travel_speed = 0.05;
  const ToolPath path = assembleToolPath(verticalLines({-4, 0, 4}, -8, 8), region, ap);
  // on (up), off (travel), on (down), off, on (up)
  ASSERT_EQ(path.segments.size(), 5u);
  const bool on[] = {true, false, true, false, true};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(path.segments[i].laser_on, on[i]);
    EXPECT_EQ(path.segments[i].layer, 3);
    EXPECT_DOUBLE_EQ(path.segments[i].start.z(), 0.004);
    EXPECT_DOUBLE_EQ(path.segments[i].speed, on[i] ? 0.02 : 0.05);
    if (i > 0) EXPECT_EQ(path.segments[i].start, path.segments[i - 1].end) << "continuous path";
  }
  EXPECT_EQ(path.segments[0].start, Point3(-4, -5, 0.004));
  EXPECT_EQ(path.segments[0].end, Point3(-4, 5, 0.004));
  EXPECT_EQ(path.segments[2].start, Point3(0, 5, 0.004));
  EXPECT_EQ(path.segments[2].end, Point3(0, -5, 0.004));
  EXPECT_EQ(path.segments[4].end, Point3(4, 5, 0.004));
  EXPECT_DOUBLE_EQ(path.laserOnLength(), 30.0);
  EXPECT_DOUBLE_EQ(path.laserOffLength(), 8.0);
}

TEST(ToolPathAssembly, HolesAreCrossedWithTheLaserOffAndEmptyLinesSkipped) {
  PolygonWithHoles p = makeRectangle(0, 0, 10, 10);
  p.holes.push_back(laam_test::square(0, 0, 4));
  std::reverse(p.holes[0].vertices.begin(), p.holes[0].vertices.end());
  AssemblyParams ap;
  ap.first_forward = false;  // first depositing line runs downwards
  const ToolPath path = assembleToolPath(verticalLines({-20, 0, 3}, -8, 8), {p}, ap);
  // x = -20 misses the region entirely and is skipped; x = 0 crosses the hole.
  ASSERT_EQ(path.segments.size(), 5u);
  EXPECT_EQ(path.segments[0].start, Point3(0, 5, 0));
  EXPECT_TRUE(path.segments[0].laser_on);
  EXPECT_FALSE(path.segments[1].laser_on);  // over the hole
  EXPECT_EQ(path.segments[1].start, Point3(0, 2, 0));
  EXPECT_EQ(path.segments[1].end, Point3(0, -2, 0));
  EXPECT_TRUE(path.segments[2].laser_on);
  EXPECT_FALSE(path.segments[3].laser_on);  // travel to the next line
  EXPECT_EQ(path.segments[4].start, Point3(3, -5, 0));
  EXPECT_EQ(path.segments[4].end, Point3(3, 5, 0));
}

TEST(ToolPathAssembly, EmptyRegionGivesEmptyPath) {
  EXPECT_TRUE(assembleToolPath(verticalLines({0, 1}, -1, 1), {}, AssemblyParams{}).segments.empty());
}

TEST(ToolPathAssembly, ShortLaserOnPiecesBecomeTravel) {
  // A region of a 10 mm square and a 0.5 mm sliver next to it; the line crosses both.
  const std::vector<PolygonWithHoles> region = {makeRectangle(0, 0, 10, 10), makeRectangle(0, 6, 10, 0.5)};
  AssemblyParams ap;
  ap.min_on_length = 1.0;
  const ToolPath path = assembleToolPath(verticalLines({0}, -8, 8), region, ap);
  // The sliver's 0.5 long piece would be laser-on without the minimum; with it the line
  // ends at the square's edge.
  ASSERT_EQ(path.segments.size(), 1u);
  EXPECT_TRUE(path.segments[0].laser_on);
  EXPECT_EQ(path.segments[0].end, Point3(0, 5, 0));
  ap.min_on_length = 0.0;
  EXPECT_EQ(assembleToolPath(verticalLines({0}, -8, 8), region, ap).segments.size(), 3u);
}
