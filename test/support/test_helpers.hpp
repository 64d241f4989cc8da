// Independent geometry used by the tests to check the library (plain even-odd ray casting in
// long double, no CGAL), so a test never checks the planner with the planner's own code.
#pragma once

#include <cmath>
#include <vector>

#include "laam_correction/geometry/geometry_types.hpp"
#include "laam_correction/planner/toolpath.hpp"

namespace laam_test {

// Even-odd test; points within tol of an edge count as "on the edge" and return onEdge.
enum class Side { Inside, Outside, OnEdge };

inline Side ringSide(const laam::Ring& r, const laam::Point2& p, double tol = 1e-10) {
  bool inside = false;
  const auto& v = r.vertices;
  for (std::size_t i = 0, n = v.size(); i < n; ++i) {
    const auto& a = v[i];
    const auto& b = v[(i + 1) % n];
    // distance to segment
    const laam::Point2 ab = b - a;
    const double t = std::max(0.0, std::min(1.0, (p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300)));
    if ((a + t * ab - p).norm() <= tol) return Side::OnEdge;
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const long double x = a.x() + (long double)(p.y() - a.y()) * (b.x() - a.x()) / (long double)(b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside ? Side::Inside : Side::Outside;
}

inline Side regionSide(const std::vector<laam::PolygonWithHoles>& region, const laam::Point2& p, double tol = 1e-10) {
  bool on_edge = false;
  for (const auto& poly : region) {
    Side s = ringSide(poly.outer, p, tol);
    if (s == Side::OnEdge) on_edge = true;
    if (s != Side::Inside) continue;
    bool in_hole = false;
    for (const auto& h : poly.holes) {
      Side hs = ringSide(h, p, tol);
      if (hs == Side::OnEdge) on_edge = true;
      if (hs != Side::Outside) in_hole = true;
    }
    if (!in_hole) return Side::Inside;
  }
  return on_edge ? Side::OnEdge : Side::Outside;
}

inline laam::Ring square(double cx, double cy, double s) {
  const double h = s / 2;
  return laam::Ring{{{cx - h, cy - h}, {cx + h, cy - h}, {cx + h, cy + h}, {cx - h, cy + h}}};
}

/// One long laser track (60 mm at 3 mm/s: 20 s of controller time), for the interlock tests.
inline laam::ToolPath longTrack() {
  laam::ToolPath p;
  laam::ToolSegment s;
  s.start = laam::Point3(0.0, 0.0, 0.0125);
  s.end = laam::Point3(0.06, 0.0, 0.0125);
  s.speed = 0.003;
  s.laser_on = true;
  p.segments.push_back(s);
  return p;
}

}  // namespace laam_test
