// Holes and varying sections as first-class (issue 17.3): nominal and correction tracks keep the
// same beam-compensation inset from a hole as from the outer wall and run up to it (no notch, no
// overreach), and a tapered part's layers are hatched on the section at the height each is laid.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "laam_correction/cad/nominal_paths.hpp"
#include "laam_correction/cad/part_nominal.hpp"
#include "laam_correction/cad/stl_shapes.hpp"
#include "laam_correction/geometry/section_query.hpp"
#include "laam_correction/planner/correction_planner.hpp"
#include "laam_correction/planner/deposition_region.hpp"
#include "laam_correction/twin/synthetic_surface.hpp"

using namespace laam;

namespace {

constexpr double kInset = 0.00085;  // m, the strategy's nominal inset

PolygonWithHoles squareHoled() {
  PolygonWithHoles s = makeRectangle(0, 0, 0.030, 0.030);
  s.holes.push_back(makeRectangle(0, 0, 0.010, 0.010).outer);
  return normalised(s);
}

PolygonWithHoles roundHoled() {
  PolygonWithHoles s = makeRectangle(0, 0, 0.030, 0.030);
  s.holes.push_back(circleRing(0, 0, 0.005, 64));
  return normalised(s);
}

// Distance of p to the hole's ring alone (m).
double holeDistance(const PolygonWithHoles& s, const Point2& p) {
  return SectionQuery(PolygonWithHoles{s.holes.front(), {}}).boundaryDistance(p.x(), p.y());
}

struct EndStats {
  int on = 0, ends_at_hole = 0, ends_at_wall = 0;
  double min_clearance = 1e9;  // m, over every sampled laser-on point
};

// Samples every laser-on segment: clearance to the nearest ring; and classifies the ends of each
// laser-on run (a run's end is where the laser switches) by the ring they stop at, each end at a
// clearance in [lo, hi] (m).
EndStats laserOnStats(const ToolPath& p, const PolygonWithHoles& section, double lo, double hi) {
  const SectionQuery q(section);
  EndStats st;
  for (std::size_t i = 0; i < p.segments.size(); ++i) {
    const ToolSegment& s = p.segments[i];
    if (!s.laser_on) continue;
    ++st.on;
    for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      const Point2 x = (s.start + t * (s.end - s.start)).head<2>();
      if (t > 0.0 && t < 1.0) EXPECT_TRUE(q.contains(x.x(), x.y())) << x.transpose();  // ends may touch
      st.min_clearance = std::min(st.min_clearance, q.boundaryDistance(x.x(), x.y()));
    }
    const bool run_starts = i == 0 || !p.segments[i - 1].laser_on;
    const bool run_ends = i + 1 == p.segments.size() || !p.segments[i + 1].laser_on;
    for (const auto& [is_end, pt] : {std::pair<bool, Point3>{run_starts, s.start}, {run_ends, s.end}}) {
      if (!is_end) continue;
      const Point2 x = pt.head<2>();
      const double d = q.boundaryDistance(x.x(), x.y());
      // Every track stops at the inset line: not short of it (a notch of missing deposit), not past it.
      EXPECT_GE(d, lo - 1e-9) << x.transpose();
      EXPECT_LE(d, hi + 2e-5) << x.transpose();  // the hatch lines slope by dx / dy = 1e-3
      (std::abs(holeDistance(section, x) - d) < 1e-9 ? st.ends_at_hole : st.ends_at_wall)++;
    }
  }
  return st;
}

}  // namespace

TEST(HolesAndTapers, NominalTracksInsetAroundHolesAsAroundTheWall) {
  NominalPathParams np;
  np.edge_inset = kInset;
  for (const PolygonWithHoles& section : {squareHoled(), roundHoled()}) {
    for (double angle : {0.0, M_PI / 2}) {
      SCOPED_TRACE(testing::Message() << section.holes.front().vertices.size() << " hole vertices, angle " << angle);
      for (int stride : {1, 3}) {
        np.track_stride = stride;
        const ToolPath p = nominalLayerPath({section}, 0.0, 0, angle, np);
        // boundaryBand's rectangles run on by w past each edge's end, beyond the mitre point of a
        // reflex vertex (the hole's vertices, seen from the material), over the next
        // m = ceil(w / edge length) edges: the inset there reaches up to w (cos a + sin a),
        // a = m * 2 pi / n (64-gon of 10 mm, 0.85 mm: m = 2, at most 1.0 mm; measured 0.95 mm).
        const auto& hv = section.holes.front().vertices;
        const double edge = (hv[1] - hv[0]).norm();
        const double a = std::ceil(kInset / edge) * 2 * M_PI / hv.size();
        const double hi = hv.size() == 4 ? kInset : kInset * (std::cos(a) + std::sin(a));
        const EndStats st = laserOnStats(p, section, kInset, hi);
        EXPECT_GT(st.on, 20);
        EXPECT_GE(st.min_clearance, kInset - 1e-9);
        EXPECT_GE(st.ends_at_hole, 2 * 8) << "lines crossing the hole stop at its inset line on both sides";
        EXPECT_GT(st.ends_at_wall, 2 * 20);
        // The hatch covers the shrunk section: laser-on length ~ its area / dx, within a line's
        // length at the outer edge and one at the hole (the 1 mm grid does not fit the shrunk sides).
        const double shrunk = area(depositionRegion(section, boundaryBand(section, kInset)));
        EXPECT_NEAR(p.laserOnLength(), shrunk / np.zigzag.dx, 0.0283 + 0.0117);
      }
    }
  }
}

TEST(HolesAndTapers, NominalTracksWithoutInsetReachTheHole) {
  NominalPathParams np;  // the paper: tracks up to the theoretical boundary, off across the hole
  const PolygonWithHoles section = roundHoled();
  const ToolPath p = nominalLayerPath({section}, 0.0, 0, 0.0, np);
  const EndStats st = laserOnStats(p, section, 0.0, 1e-9);
  EXPECT_GE(st.min_clearance, -1e-12);
  EXPECT_GE(st.ends_at_hole, 16);
}

TEST(HolesAndTapers, CorrectionTracksKeepTheirInsetAndTrimAtHoles) {
  // A saddle (low centre) on the holed block: the planner corrects over most of the section.
  SyntheticSurfaceParams s;
  s.points_x = s.points_y = 150;
  s.saddle = 0.0016;
  s.base_z = 0.002;
  PlannerParams pp;
  pp.filter.outlier_mean_k = 0;
  pp.region_inset = kInset;
  pp.end_trim = 0.0005;
  pp.track_stride = 3;
  pp.alternate_hatch = true;
  for (const PolygonWithHoles& section : {squareHoled(), roundHoled()}) {
    SCOPED_TRACE(section.holes.front().vertices.size());
    const CorrectionPlan plan = planCorrection(*syntheticSurface(s), section, pp);
    ASSERT_TRUE(plan.correct);
    ASSERT_FALSE(plan.layers.empty());
    const SectionQuery q(section);
    int near_hole = 0;
    for (const auto& layer : plan.layers)
      for (const auto& seg : layer.toolpath.segments) {
        if (!seg.laser_on) continue;
        for (double t : {0.0, 0.5, 1.0}) {
          const Point2 x = (seg.start + t * (seg.end - seg.start)).head<2>();
          ASSERT_TRUE(q.contains(x.x(), x.y())) << "laser on in the hole or outside the part: " << x.transpose();
          // region inset plus the end trim along the track (at a hole as at the wall)
          EXPECT_GE(q.boundaryDistance(x.x(), x.y()), kInset - 1e-9) << x.transpose();
          if (holeDistance(section, x) < kInset + pp.end_trim + 2e-4) ++near_hole;
        }
      }
    EXPECT_GT(near_hole, 4) << "the correction reaches the hole's inset line, not only the wall's";
  }
}

TEST(HolesAndTapers, TaperedLayersAreHatchedOnTheSectionAtTheirOwnHeight) {
  const auto taper = std::make_shared<const PartMesh>(taperedBlockMesh(0.030, 0.030, 0.006, 0.6));
  const auto section_at = partSections(taper);
  NominalPathParams np;
  const double h = np.layer_height;
  // Side of the frustum's square at height z: 30 mm at the bottom, 18 mm at 6 mm.
  auto side = [](double z) { return 0.030 - (0.012 / 0.006) * z; };
  for (int k = 0; k < 12; ++k) {
    SCOPED_TRACE(k);
    const ToolPath p = nominalLayer(*taper, k, np);
    double reach = 0;  // largest |x| or |y| of a laser-on point
    for (const auto& s : p.segments)
      if (s.laser_on)
        for (const auto& e : {s.start, s.end}) reach = std::max({reach, std::abs(e.x()), std::abs(e.y())});
    // The mid-height section, not the base (which is a layer's taper, 1 mm, wider).
    EXPECT_LE(reach, 0.5 * side((k + 0.5) * h) + 1e-6);
    EXPECT_GT(reach, 0.5 * side((k + 0.5) * h) - np.zigzag.dx);
    // The same section the runner asks for at a layer laid at any height z: the one at z + h/2.
    const auto sec = section_at(k * h + 0.5 * h);
    ASSERT_EQ(sec.size(), 1u);
    EXPECT_NEAR(area(sec), std::pow(side((k + 0.5) * h), 2), 1e-9);
    const ToolPath same = nominalLayerPath(sec, k * h, k, np.hatch_angles_rad[k % 2], np);
    EXPECT_NEAR(same.laserOnLength(), p.laserOnLength(), 1e-12);
  }
  // Above the top there is nothing to lay.
  EXPECT_TRUE(section_at(0.0061).empty());
  EXPECT_EQ(section_at(0.006).size(), 1u) << "the top face's outline, for the last scan";
}
