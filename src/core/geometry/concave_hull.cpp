#include "laam_correction/geometry/concave_hull.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <queue>
#include <stdexcept>
#include <tuple>

namespace laam {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Fb = CGAL::Triangulation_face_base_with_info_2<char, K>;  // 1: face still in the hull
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using DT = CGAL::Delaunay_triangulation_2<K, Tds>;
using Face = DT::Face_handle;

struct Candidate {
  double length;
  int lo, hi;  // vertex indices of the edge: deterministic tie-break
  Face face;
  int index;                                  // edge opposite face->vertex(index)
  bool operator<(const Candidate& o) const {  // max-heap: longest first
    return std::tie(length, lo, hi) < std::tie(o.length, o.lo, o.hi);
  }
};

}  // namespace

ConcaveHull concaveHull(const std::vector<Point2>& input, double delta) {
  if (!(delta > 0.0)) throw std::invalid_argument("concave hull tolerance delta must be > 0 m");
  ConcaveHull result;

  std::vector<Point2> pts;
  pts.reserve(input.size());
  for (const auto& p : input)
    if (std::isfinite(p.x()) && std::isfinite(p.y())) pts.push_back(p);
  std::sort(pts.begin(), pts.end(),
            [](const Point2& a, const Point2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) {
    result.status = HullStatus::TooFewPoints;
    return result;
  }

  std::vector<std::pair<K::Point_2, int>> with_info;
  with_info.reserve(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i)
    with_info.emplace_back(K::Point_2(pts[i].x(), pts[i].y()), static_cast<int>(i));
  DT dt;
  dt.insert(with_info.begin(), with_info.end());

  if (dt.dimension() < 2) {
    // Sorted lexicographically, so the first and last points are the extremes of the line.
    result.status = HullStatus::Collinear;
    result.ring.vertices = {pts.front(), pts.back()};
    return result;
  }

  auto outside = [&](Face f) { return dt.is_infinite(f) || f->info() == 0; };
  auto edge_length = [&](Face f, int i) {
    const auto& a = f->vertex(DT::cw(i))->point();
    const auto& b = f->vertex(DT::ccw(i))->point();
    return std::sqrt(CGAL::squared_distance(a, b));
  };
  std::priority_queue<Candidate> heap;
  auto push_if_long = [&](Face f, int i) {
    const double len = edge_length(f, i);
    if (len > delta) {
      int a = f->vertex(DT::cw(i))->info(), b = f->vertex(DT::ccw(i))->info();
      heap.push({len, std::min(a, b), std::max(a, b), f, i});
    }
  };

  std::vector<char> on_boundary(pts.size(), 0);
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) f->info() = 1;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    for (int i = 0; i < 3; ++i) {
      if (!dt.is_infinite(f->neighbor(i))) continue;
      on_boundary[f->vertex(DT::cw(i))->info()] = 1;
      on_boundary[f->vertex(DT::ccw(i))->info()] = 1;
      push_if_long(f, i);
    }
  }

  while (!heap.empty()) {
    const Candidate c = heap.top();
    heap.pop();
    Face f = c.face;
    if (f->info() == 0) continue;  // already carved away
    int boundary_edges = 0;
    for (int j = 0; j < 3; ++j) boundary_edges += outside(f->neighbor(j)) ? 1 : 0;
    // Both rules keep the hull one simple polygon; a skipped edge can never become removable
    // later (boundary counts only grow and boundary vertices stay on the boundary).
    if (boundary_edges > 1) continue;
    const int inner = f->vertex(c.index)->info();
    if (on_boundary[inner]) continue;
    f->info() = 0;
    on_boundary[inner] = 1;
    ++result.removed_triangles;
    for (int j = 0; j < 3; ++j) {
      if (j == c.index) continue;
      Face g = f->neighbor(j);
      push_if_long(g, g->index(f));
    }
  }

  // Walk the boundary: each kept face's boundary edge runs ccw(i) -> cw(i) with the face on its
  // left, so following the edges gives the CCW ring.
  std::vector<int> next(pts.size(), -1);
  int edges = 0, start = -1;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    if (f->info() == 0) continue;
    for (int i = 0; i < 3; ++i) {
      if (!outside(f->neighbor(i))) continue;
      const int a = f->vertex(DT::ccw(i))->info();
      const int b = f->vertex(DT::cw(i))->info();
      next[a] = b;
      ++edges;
      if (start < 0 || a < start) start = a;
    }
  }
  int v = start;
  do {
    result.ring.vertices.push_back(pts[v]);
    v = next[v];
  } while (v != start && v >= 0 && static_cast<int>(result.ring.vertices.size()) <= edges);
  if (v != start || static_cast<int>(result.ring.vertices.size()) != edges)
    throw std::logic_error("concave hull boundary is not a single ring (internal error)");
  result.status = HullStatus::Ok;
  return result;
}

}  // namespace laam
