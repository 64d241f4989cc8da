// Nominal layer paths: deposit only inside the section, alternate hatch direction, 1 mm spacing.
#include <gtest/gtest.h>

#include <cmath>

#include "laam_correction/cad/nominal_paths.hpp"
#include "laam_correction/cad/stl_shapes.hpp"
#include "laam_correction/planner/correction_planner.hpp"
#include "test_helpers.hpp"

using laam::NominalPathParams;
using laam::PartMesh;
using laam::Point2;
using laam::ToolPath;
using laam_test::Side;

namespace {

// Every laser-on segment: both ends inside or on the section, and sample points strictly inside.
void expectOnInside(const ToolPath& p, const std::vector<laam::PolygonWithHoles>& section) {
  int on = 0;
  for (const auto& s : p.segments) {
    if (!s.laser_on) continue;
    ++on;
    for (double t : {0.01, 0.25, 0.5, 0.75, 0.99}) {
      const Point2 q = (s.start + t * (s.end - s.start)).head<2>();
      EXPECT_EQ(laam_test::regionSide(section, q, 1e-9), Side::Inside) << q.transpose();
    }
  }
  EXPECT_GT(on, 0);
}

// Direction of the first laser-on segment, made to point into the upper half plane.
Point2 hatchDirection(const ToolPath& p) {
  for (const auto& s : p.segments)
    if (s.laser_on) {
      Point2 d = (s.end - s.start).head<2>().normalized();
      if (d.y() < 0 || (d.y() == 0 && d.x() < 0)) d = -d;
      return d;
    }
  return Point2::Zero();
}

}  // namespace

TEST(NominalPaths, BoxLayersAlternateAndStayInside) {
  PartMesh part(laam::boxMesh(0.030, 0.030, 0.016));
  NominalPathParams np;
  EXPECT_EQ(laam::nominalLayerCount(part, np.layer_height), 32);
  const auto layers = laam::nominalLayers(part, 0, 4, np);
  ASSERT_EQ(layers.size(), 4u);
  const auto section = part.slice(0.001);
  for (int k = 0; k < 4; ++k) {
    SCOPED_TRACE(k);
    expectOnInside(layers[k], section);
    for (const auto& s : layers[k].segments) {
      EXPECT_EQ(s.layer, k);
      EXPECT_DOUBLE_EQ(s.start.z(), k * 0.0005);
      EXPECT_DOUBLE_EQ(s.end.z(), k * 0.0005);
      EXPECT_DOUBLE_EQ(s.speed, s.laser_on ? 0.02 : np.travel_speed);
    }
    // ~30 lines of 30 mm at 1 mm spacing: about 0.9 m of deposit per layer.
    EXPECT_NEAR(layers[k].laserOnLength(), 0.030 * 0.030 / 0.001, 0.03);
  }
  const Point2 d0 = hatchDirection(layers[0]), d1 = hatchDirection(layers[1]), d2 = hatchDirection(layers[2]);
  EXPECT_NEAR(std::abs(d0.dot(d1)), 0.0, 1e-9);  // perpendicular hatches
  EXPECT_NEAR(d0.dot(d2), 1.0, 1e-12);           // period two
  EXPECT_GT(std::abs(d0.y()), 0.999);            // layer 0: along (dx, dy) = (1 mm, 1 m), almost +y
}

TEST(NominalPaths, HatchSpacingIsDx) {
  NominalPathParams np;
  np.zigzag.dx = 0.001;
  np.zigzag.dy = 1.0;
  const std::vector<laam::PolygonWithHoles> sec{laam::makeRectangle(0.001, -0.002, 0.020, 0.012)};
  for (double angle : {0.0, M_PI / 2, M_PI / 6}) {
    SCOPED_TRACE(angle);
    const ToolPath p = laam::nominalLayerPath(sec, 0.0, 0, angle, np);
    expectOnInside(p, sec);
    // Offsets of the laser-on lines along the hatch normal: consecutive ones differ by the
    // perpendicular spacing dx*sin(atan2(dy, dx)).
    Point2 d = hatchDirection(p);
    const Point2 n(-d.y(), d.x());
    std::vector<double> off;
    for (const auto& s : p.segments)
      if (s.laser_on) {
        EXPECT_NEAR(std::abs((s.end - s.start).head<2>().normalized().dot(d)), 1.0, 1e-9);
        off.push_back(n.dot(s.start.head<2>()));
      }
    std::sort(off.begin(), off.end());
    off.erase(std::unique(off.begin(), off.end(), [](double a, double b) { return std::abs(a - b) < 1e-7; }),
              off.end());
    ASSERT_GT(off.size(), 5u);
    const double spacing = 0.001 * std::sin(std::atan2(1.0, 0.001));
    for (std::size_t i = 1; i < off.size(); ++i) EXPECT_NEAR(off[i] - off[i - 1], spacing, 1e-8);
  }
}

TEST(NominalPaths, HoledAndTaperedSections) {
  NominalPathParams np;
  PartMesh holed(laam::holedBlockMesh(0.030, 0.030, 0.005, 0.010, 0.010));
  const auto l1 = laam::nominalLayer(holed, 1, np);
  const auto sec = holed.slice(0.0005);
  ASSERT_EQ(sec.front().holes.size(), 1u);
  expectOnInside(l1, sec);  // never on across the hole
  EXPECT_NEAR(l1.laserOnLength(), laam::area(sec) / 0.001, 0.03);

  PartMesh taper(laam::taperedBlockMesh(0.030, 0.030, 0.010, 0.5));
  const auto bottom = laam::nominalLayer(taper, 0, np);
  const auto top = laam::nominalLayer(taper, 19, np);
  expectOnInside(top, taper.slice(19 * 0.0005));
  EXPECT_LT(top.laserOnLength(), 0.35 * bottom.laserOnLength());    // (0.5 + 0.025)^2 of the area
  EXPECT_TRUE(laam::nominalLayer(taper, 20, np).segments.empty());  // above the part
}

TEST(NominalPaths, LShapeAndBadParams) {
  NominalPathParams np;
  PartMesh l(laam::lBlockMesh(0.030, 0.030, 0.004, 0.015, 0.015));
  const auto p = laam::nominalLayer(l, 2, np);
  expectOnInside(p, l.slice(0.001));
  np.zigzag.nl = 3;
  EXPECT_THROW(laam::nominalLayer(l, 0, np), laam::PlanningError);
  np = NominalPathParams();
  np.hatch_angles_rad.clear();
  EXPECT_THROW(laam::nominalLayer(l, 0, np), std::invalid_argument);
}

TEST(NominalPaths, EdgeInsetKeepsTracksOffTheWallAndStrideKeepsTheTracks) {
  const std::vector<laam::PolygonWithHoles> section = {laam::makeRectangle(0, 0, 0.030, 0.030)};
  NominalPathParams np;
  const ToolPath plain = laam::nominalLayerPath(section, 0.0, 0, 0.0, np);
  np.edge_inset = 0.0005;
  const ToolPath inset = laam::nominalLayerPath(section, 0.0, 0, 0.0, np);
  for (const auto& s : inset.segments) {
    if (!s.laser_on) continue;
    for (const auto& q : {s.start, s.end}) EXPECT_LE(std::max(std::abs(q.x()), std::abs(q.y())), 0.0145 + 1e-9);
  }
  // 29 full lines (x = -14 .. 14 mm) trimmed by 0.5 mm at each end; the half line on x = +-15 mm
  // along the wall is gone.
  EXPECT_NEAR(inset.laserOnLength(), 29 * 0.029, 2e-4);
  EXPECT_GT(plain.laserOnLength(), inset.laserOnLength() + 0.015);
  np.edge_inset = 0.0;
  np.track_stride = 3;
  const ToolPath strided = laam::nominalLayerPath(section, 0.0, 0, 0.0, np);
  EXPECT_NEAR(strided.laserOnLength(), plain.laserOnLength(), 1e-9);
  np.track_stride = 0;
  EXPECT_THROW(laam::nominalLayerPath(section, 0.0, 0, 0.0, np), std::invalid_argument);
  np.track_stride = 1;
  np.edge_inset = -1e-3;
  EXPECT_THROW(laam::nominalLayerPath(section, 0.0, 0, 0.0, np), std::invalid_argument);
}
