// Step 7: line-polygon segmentation of the paper's Appendix B. A line is intersected with every
// exterior and interior edge of the region; the intersection parameters are sorted along the
// line and each piece between two of them is labelled by testing a point inside it: laser-on
// when inside the region, laser-off in a hole or outside. Everything is decided with CGAL's
// exact predicates and constructions, so lines through vertices and lines collinear with an
// edge are classified exactly. A piece lying ON the boundary (collinear with an edge) is
// laser-off: we never deposit along the rim of a bulge or outside the part.
#pragma once

#include <vector>

#include "laam_correction/geometry/geometry_types.hpp"

namespace laam {

/// One piece of a grid line, from a to b (m), with the laser on or off.
struct LinePiece {
  Point2 a;
  Point2 b;
  bool laser_on = false;
};

/// Pieces cover a..b in order, consecutive pieces have different labels.
std::vector<LinePiece> segmentLine(const Point2& a, const Point2& b, const std::vector<PolygonWithHoles>& region);

/// Exact point-in-region test used for labelling: true when strictly inside an outer ring and
/// strictly outside each of its holes.
bool strictlyInsideRegion(const Point2& p, const std::vector<PolygonWithHoles>& region);

}  // namespace laam
