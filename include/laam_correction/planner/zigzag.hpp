// Step 6 (paper Fig. 12): zigzag grid lines. The paper's three parameters:
//   dx  interval of the lines along X (m),
//   dy  with dx sets the slope: the lines run along (dx, dy); dx/dy = 1 is 45 degrees and a
//       larger dy brings them closer to 90 degrees (authors: dx = 1 mm, dy = 1000 mm),
//   nl  extent of the grid: lines k = -nl..nl cross the X axis through the origin at
//       x = origin.x + k*dx (authors: 150).
// The perpendicular spacing of the lines is dx*|sin(atan2(dy, dx))|.
#pragma once

#include <utility>
#include <vector>

#include "laam_correction/geometry/geometry_types.hpp"

namespace laam {

/// The zigzag grid of lines along (dx, dy), dx apart, indices -nl..nl (the authors' parameters).
struct ZigzagParams {
  double dx = 0.001;  // m
  double dy = 1.0;    // m (sign sets the diagonal; must not be 0)
  int nl = 150;       // lines each side of the origin
};

/// One line of the grid clipped to the box, a to b (m).
struct GridLine {
  int k = 0;  // index in -nl..nl
  Point2 a;   // start, on the boundary of the clipping box
  Point2 b;   // end
};

/// The lines of the grid that cross the clipping box.
struct ZigzagGrid {
  std::vector<GridLine> lines;  // lines that cross the box, ordered by k, all pointing along (dx, dy)
  bool covers_box = false;      // false when k = -nl..nl cannot reach every corner of the box
};

/// Lines of the grid anchored at origin, clipped to the axis-aligned box [min, max].
/// Throws std::invalid_argument for dx <= 0, dy == 0, nl < 0 or a non-finite value.
ZigzagGrid zigzagGrid(const ZigzagParams& params, const Point2& origin, const Point2& box_min, const Point2& box_max);

}  // namespace laam
