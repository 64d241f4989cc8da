#include "laam_correction/geometry/geometry_types.hpp"
#include "laam_correction/planner/toolpath.hpp"

namespace laam {

double signedArea(const Ring& ring) {
  const auto& v = ring.vertices;
  double twice = 0.0;
  for (std::size_t i = 0, n = v.size(); i < n; ++i) {
    const Point2& p = v[i];
    const Point2& q = v[(i + 1) % n];
    twice += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * twice;
}

double area(const PolygonWithHoles& polygon) {
  double a = std::abs(signedArea(polygon.outer));
  for (const Ring& hole : polygon.holes) a -= std::abs(signedArea(hole));
  return a;
}

double area(const std::vector<PolygonWithHoles>& polygons) {
  double a = 0.0;
  for (const auto& p : polygons) a += area(p);
  return a;
}

PolygonWithHoles makeRectangle(double cx, double cy, double sx, double sy) {
  PolygonWithHoles r;
  const double hx = 0.5 * sx, hy = 0.5 * sy;
  r.outer.vertices = {{cx - hx, cy - hy}, {cx + hx, cy - hy}, {cx + hx, cy + hy}, {cx - hx, cy + hy}};
  return r;
}

double ToolPath::laserOnLength() const {
  double l = 0.0;
  for (const auto& s : segments)
    if (s.laser_on) l += (s.end - s.start).norm();
  return l;
}

double ToolPath::laserOffLength() const {
  double l = 0.0;
  for (const auto& s : segments)
    if (!s.laser_on) l += (s.end - s.start).norm();
  return l;
}

}  // namespace laam
