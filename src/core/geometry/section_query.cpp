#include "laam_correction/geometry/section_query.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>

#include <algorithm>
#include <limits>

namespace laam {
namespace {

using IK = CGAL::Exact_predicates_inexact_constructions_kernel;

CGAL::Bounded_side side(const std::vector<Point2>& ring, double x, double y) {
  // bounded_side_2 wants an iterator range of kernel points.
  static thread_local std::vector<IK::Point_2> pts;
  pts.clear();
  for (const auto& p : ring) pts.emplace_back(p.x(), p.y());
  return CGAL::bounded_side_2(pts.begin(), pts.end(), IK::Point_2(x, y), IK());
}

double ringDistance(const std::vector<Point2>& ring, const Point2& q) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < ring.size(); ++e) {
    const Point2& a = ring[e];
    const Point2 ab = ring[(e + 1) % ring.size()] - a;
    const double t = std::clamp((q - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    best = std::min(best, (a + t * ab - q).norm());
  }
  return best;
}

}  // namespace

SectionQuery::SectionQuery(const std::vector<PolygonWithHoles>& section) {
  for (const auto& p : section) {
    Poly poly;
    poly.outer = p.outer.vertices;
    for (const auto& h : p.holes) poly.holes.push_back(h.vertices);
    polys_.push_back(std::move(poly));
  }
}

bool SectionQuery::contains(double x, double y) const {
  for (const auto& p : polys_) {
    if (side(p.outer, x, y) == CGAL::ON_UNBOUNDED_SIDE) continue;
    bool in_hole = false;
    for (const auto& h : p.holes) in_hole |= side(h, x, y) == CGAL::ON_BOUNDED_SIDE;
    if (!in_hole) return true;
  }
  return false;
}

double SectionQuery::boundaryDistance(double x, double y) const {
  const Point2 q(x, y);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : polys_) {
    best = std::min(best, ringDistance(p.outer, q));
    for (const auto& h : p.holes) best = std::min(best, ringDistance(h, q));
  }
  return best;
}

}  // namespace laam
