#include "laam_correction/planner/zigzag.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace laam {

ZigzagGrid zigzagGrid(const ZigzagParams& params, const Point2& origin, const Point2& box_min, const Point2& box_max) {
  if (!(params.dx > 0.0) || !std::isfinite(params.dx)) throw std::invalid_argument("zigzag dx must be > 0 m");
  if (params.dy == 0.0 || !std::isfinite(params.dy))
    throw std::invalid_argument("zigzag dy must be non-zero (dy = 0 would make every line coincide)");
  if (params.nl < 0) throw std::invalid_argument("zigzag nl must be >= 0");
  if (!origin.allFinite() || !box_min.allFinite() || !box_max.allFinite())
    throw std::invalid_argument("zigzag grid box and origin must be finite");

  ZigzagGrid grid;
  const Point2 d = Point2(params.dx, params.dy).normalized();

  // Coverage: the line through each box corner must have an index within -nl..nl.
  const double k_limit = params.nl + 1e-9;
  grid.covers_box = true;
  for (const Point2& c : {box_min, box_max, Point2(box_min.x(), box_max.y()), Point2(box_max.x(), box_min.y())}) {
    const double x_axis = c.x() - (c.y() - origin.y()) * params.dx / params.dy;
    const double k = (x_axis - origin.x()) / params.dx;
    if (std::abs(k) > k_limit) grid.covers_box = false;
  }

  for (int k = -params.nl; k <= params.nl; ++k) {
    const Point2 p(origin.x() + k * params.dx, origin.y());
    // Liang-Barsky clipping of p + t d against the box.
    double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
    bool empty = false;
    for (int axis = 0; axis < 2 && !empty; ++axis) {
      if (d[axis] == 0.0) {
        if (p[axis] < box_min[axis] || p[axis] > box_max[axis]) empty = true;
        continue;
      }
      double ta = (box_min[axis] - p[axis]) / d[axis], tb = (box_max[axis] - p[axis]) / d[axis];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (empty || !(t1 > t0)) continue;
    grid.lines.push_back({k, p + t0 * d, p + t1 * d});
  }
  return grid;
}

}  // namespace laam
