// Step 4: the concave hull of the paper's Appendix A. A Delaunay triangulation (CGAL) of the
// cluster gives the convex hull; outer-boundary edges longer than the tolerance delta are then
// removed one triangle at a time, longest first, except when the triangle has more than one
// boundary edge or its inner vertex is already on the boundary (either would split the
// polygon). The result is one simple counter-clockwise polygon. Smaller delta, tighter hull.
#pragma once

#include <vector>

#include "laam_correction/geometry/geometry_types.hpp"

namespace laam {

/// What the hull of a point set turned out to be.
enum class HullStatus {
  Ok,            // a simple CCW polygon with >= 3 vertices
  TooFewPoints,  // fewer than 3 distinct points: ring is empty (Appendix A returns null)
  Collinear,     // all points on one line: ring holds the two extreme points only
};

/// A concave hull (Appendix A) of one cluster's points, m.
struct ConcaveHull {
  HullStatus status = HullStatus::TooFewPoints;
  Ring ring;                  // CCW, closing vertex not repeated
  int removed_triangles = 0;  // triangles carved away from the convex hull
};

/// delta in metres (paper: 4 mm). Duplicated points are merged first.
ConcaveHull concaveHull(const std::vector<Point2>& points, double delta);

}  // namespace laam
