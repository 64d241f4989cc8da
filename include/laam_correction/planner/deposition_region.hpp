// Step 5 (paper Fig. 10): the deposition region is the theoretical cross-section minus the
// union of the bulge hulls, computed with CGAL's Boolean set operations on exact coordinates.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "laam_correction/geometry/geometry_types.hpp"

namespace laam {

/// A polygon that is not simple, not closed or wrongly oriented; what() says which.
class InvalidPolygon : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Throws InvalidPolygon with a one-line reason when the polygon is not usable as a
/// cross-section: fewer than 3 vertices, non-finite coordinates, a self-intersecting ring,
/// a hole outside the outer ring or overlapping another hole.
void validatePolygon(const PolygonWithHoles& polygon);

/// Normalises orientation (outer CCW, holes CW) and returns a copy.
PolygonWithHoles normalised(const PolygonWithHoles& polygon);

/// cross_section minus the union of the hulls. Hulls may cross, touch or lie outside the
/// cross-section. Rings with fewer than 3 vertices are ignored. The result has outer rings
/// CCW and holes CW; its vertices are the exact result rounded to double.
std::vector<PolygonWithHoles> depositionRegion(const PolygonWithHoles& cross_section, const std::vector<Ring>& hulls);

/// The part of cross_section covered by the union of the rings (they may overlap, touch or
/// reach outside it), exact CGAL Boolean operations; same conventions as depositionRegion.
std::vector<PolygonWithHoles> coveredPart(const PolygonWithHoles& cross_section, const std::vector<Ring>& rings);

/// A bulge whose hull encloses low areas: the hull minus its dents (hulls of the below-plane
/// points it encloses; a raised rim around a low centre, as the saddle of an uncorrected block).
struct BulgeShape {
  Ring hull;
  std::vector<Ring> dents;
};

/// cross_section minus the union of (hull minus its own dents) over the bulges: a dent gives
/// area back only to the bulge that encloses it, never to another bulge lying inside it.
/// See docs/algorithms.md.
std::vector<PolygonWithHoles> depositionRegion(const PolygonWithHoles& cross_section,
                                               const std::vector<BulgeShape>& bulges);

}  // namespace laam
