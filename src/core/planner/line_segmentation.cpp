#include "laam_correction/planner/line_segmentation.hpp"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/intersections.h>

#include <algorithm>

namespace laam {
namespace {

using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using IK = CGAL::Exact_predicates_inexact_constructions_kernel;
using EPoint = EK::Point_2;
using FT = EK::FT;

EPoint exact(const Point2& p) { return EPoint(p.x(), p.y()); }

bool insideExact(const EPoint& p, const std::vector<PolygonWithHoles>& region,
                 const std::vector<std::vector<std::vector<EPoint>>>& rings) {
  for (std::size_t i = 0; i < region.size(); ++i) {
    const auto& outer = rings[i][0];
    if (CGAL::bounded_side_2(outer.begin(), outer.end(), p, EK()) != CGAL::ON_BOUNDED_SIDE) continue;
    bool in_hole = false;
    for (std::size_t h = 1; h < rings[i].size() && !in_hole; ++h)
      in_hole = CGAL::bounded_side_2(rings[i][h].begin(), rings[i][h].end(), p, EK()) != CGAL::ON_UNBOUNDED_SIDE;
    if (!in_hole) return true;
  }
  return false;
}

std::vector<std::vector<std::vector<EPoint>>> exactRings(const std::vector<PolygonWithHoles>& region) {
  std::vector<std::vector<std::vector<EPoint>>> rings(region.size());
  for (std::size_t i = 0; i < region.size(); ++i) {
    auto add = [&](const Ring& r) {
      std::vector<EPoint> v;
      v.reserve(r.vertices.size());
      for (const auto& p : r.vertices) v.push_back(exact(p));
      rings[i].push_back(std::move(v));
    };
    add(region[i].outer);
    for (const auto& h : region[i].holes) add(h);
  }
  return rings;
}

}  // namespace

bool strictlyInsideRegion(const Point2& p, const std::vector<PolygonWithHoles>& region) {
  return insideExact(exact(p), region, exactRings(region));
}

std::vector<LinePiece> segmentLine(const Point2& a, const Point2& b, const std::vector<PolygonWithHoles>& region) {
  std::vector<LinePiece> pieces;
  if (a == b) return pieces;
  const EPoint A = exact(a), B = exact(b);
  const EK::Segment_2 line(A, B);
  const EK::Vector_2 AB = B - A;
  const FT len2 = AB.squared_length();
  const IK::Point_2 ia(a.x(), a.y()), ib(b.x(), b.y());

  // Parameters t in [0, 1] of every intersection with an exterior or interior edge.
  std::vector<FT> ts = {FT(0), FT(1)};
  auto param = [&](const EPoint& p) { return ((p - A) * AB) / len2; };
  const auto rings = exactRings(region);
  for (std::size_t i = 0; i < region.size(); ++i) {
    std::vector<const Ring*> plain = {&region[i].outer};
    for (const auto& h : region[i].holes) plain.push_back(&h);
    for (std::size_t r = 0; r < plain.size(); ++r) {
      const auto& v = plain[r]->vertices;
      const auto& ev = rings[i][r];
      for (std::size_t e = 0, n = v.size(); e < n; ++e) {
        const std::size_t f = (e + 1) % n;
        // Exact (filtered) orientation on the double inputs rejects edges that lie strictly on
        // one side of the line before any exact construction is paid for.
        const auto o1 = CGAL::orientation(ia, ib, IK::Point_2(v[e].x(), v[e].y()));
        const auto o2 = CGAL::orientation(ia, ib, IK::Point_2(v[f].x(), v[f].y()));
        if (o1 == o2 && o1 != CGAL::COLLINEAR) continue;
        const EK::Segment_2 edge(ev[e], ev[f]);
        const auto hit = CGAL::intersection(line, edge);
        if (!hit) continue;
        if (const EPoint* p = boost::get<EPoint>(&*hit)) {
          ts.push_back(param(*p));
        } else if (const EK::Segment_2* s = boost::get<EK::Segment_2>(&*hit)) {
          ts.push_back(param(s->source()));
          ts.push_back(param(s->target()));
        }
      }
    }
  }
  std::sort(ts.begin(), ts.end());
  ts.erase(std::unique(ts.begin(), ts.end()), ts.end());

  for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
    if (ts[k] < FT(0) || ts[k + 1] > FT(1)) continue;
    const EPoint mid = A + AB * ((ts[k] + ts[k + 1]) / FT(2));
    const bool on = insideExact(mid, region, rings);
    const EPoint p = A + AB * ts[k], q = A + AB * ts[k + 1];
    const Point2 pd(CGAL::to_double(p.x()), CGAL::to_double(p.y()));
    const Point2 qd(CGAL::to_double(q.x()), CGAL::to_double(q.y()));
    if (!pieces.empty() && pieces.back().laser_on == on) {
      pieces.back().b = qd;  // merge: e.g. a line that only touches a vertex
    } else {
      pieces.push_back({pd, qd, on});
    }
  }
  if (!pieces.empty()) {
    pieces.front().a = a;
    pieces.back().b = b;
  }
  return pieces;
}

}  // namespace laam
