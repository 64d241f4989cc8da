#include "laam_correction/cad/stl_shapes.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_triangulation_decomposition_2.h>
#include <CGAL/Polygon_with_holes_2.h>

#include <cmath>
#include <map>
#include <stdexcept>

#include "laam_correction/planner/deposition_region.hpp"

namespace laam {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

// Triangles of the cap, as indices into the concatenated ring vertices (outer, then holes).
std::vector<std::array<std::size_t, 3>> capTriangles(const PolygonWithHoles& s) {
  std::map<std::pair<double, double>, std::size_t> index;
  CGAL::Polygon_2<K> outer;
  std::size_t next = 0;
  for (const auto& v : s.outer.vertices) {
    outer.push_back(K::Point_2(v.x(), v.y()));
    index[{v.x(), v.y()}] = next++;
  }
  CGAL::Polygon_with_holes_2<K> pwh(outer);
  for (const Ring& h : s.holes) {
    CGAL::Polygon_2<K> hole;
    for (const auto& v : h.vertices) {
      hole.push_back(K::Point_2(v.x(), v.y()));
      index[{v.x(), v.y()}] = next++;
    }
    pwh.add_hole(hole);
  }
  if (index.size() != next) throw InvalidPolygon("section has repeated vertices");
  std::vector<CGAL::Polygon_2<K>> tris;
  CGAL::Polygon_triangulation_decomposition_2<K>()(pwh, std::back_inserter(tris));
  std::vector<std::array<std::size_t, 3>> out;
  for (const auto& t : tris) {
    std::array<std::size_t, 3> f{};
    for (int k = 0; k < 3; ++k) {
      const auto it = index.find({t[k].x(), t[k].y()});
      // Non-crossing constraints add no Steiner point, so every corner is a section vertex.
      if (it == index.end()) throw std::logic_error("cap triangulation created a new vertex");
      f[k] = it->second;
    }
    if (t.orientation() == CGAL::CLOCKWISE) std::swap(f[1], f[2]);
    out.push_back(f);
  }
  return out;
}

}  // namespace

TriangleSoup extrudeSection(const PolygonWithHoles& section_in, double z0, double z1, double top_scale) {
  validatePolygon(section_in);
  if (!(z1 > z0)) throw std::invalid_argument("extrusion needs z1 > z0");
  if (!(top_scale > 0)) throw std::invalid_argument("extrusion top_scale must be > 0");
  const PolygonWithHoles s = normalised(section_in);  // outer CCW, holes CW
  std::vector<const Ring*> rings{&s.outer};
  for (const Ring& h : s.holes) rings.push_back(&h);

  TriangleSoup m;
  std::size_t n = 0;
  for (const Ring* r : rings) n += r->vertices.size();
  for (const Ring* r : rings)
    for (const auto& v : r->vertices) m.points.emplace_back(v.x(), v.y(), z0);
  for (const Ring* r : rings)
    for (const auto& v : r->vertices) m.points.emplace_back(top_scale * v.x(), top_scale * v.y(), z1);

  for (const auto& t : capTriangles(s)) {
    m.triangles.push_back({t[0], t[2], t[1]});              // bottom: seen from below
    m.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});  // top
  }
  // Walls: with the outer ring CCW and holes CW the solid is on the left of every edge, so
  // (a0, b0, b1) faces away from it.
  std::size_t base = 0;
  for (const Ring* r : rings) {
    const std::size_t k = r->vertices.size();
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t a0 = base + i, b0 = base + (i + 1) % k;
      m.triangles.push_back({a0, b0, b0 + n});
      m.triangles.push_back({a0, b0 + n, a0 + n});
    }
    base += k;
  }
  return m;
}

TriangleSoup boxMesh(double sx, double sy, double sz) { return extrudeSection(makeRectangle(0, 0, sx, sy), 0, sz); }

TriangleSoup taperedBlockMesh(double sx, double sy, double sz, double top_scale) {
  return extrudeSection(makeRectangle(0, 0, sx, sy), 0, sz, top_scale);
}

TriangleSoup holedBlockMesh(double sx, double sy, double sz, double hx, double hy) {
  PolygonWithHoles s = makeRectangle(0, 0, sx, sy);
  s.holes.push_back(makeRectangle(0, 0, hx, hy).outer);
  return extrudeSection(s, 0, sz);
}

Ring circleRing(double cx, double cy, double r, int segments) {
  if (!(r > 0) || segments < 3) throw std::invalid_argument("circleRing needs r > 0 m and at least 3 segments");
  Ring ring;
  for (int k = 0; k < segments; ++k) {
    const double a = 2.0 * M_PI * k / segments;
    ring.vertices.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
  }
  return ring;
}

TriangleSoup cylinderMesh(double d, double sz, int segments) {
  return extrudeSection(PolygonWithHoles{circleRing(0, 0, 0.5 * d, segments), {}}, 0, sz);
}

TriangleSoup roundHoledBlockMesh(double sx, double sy, double sz, double d, int segments) {
  PolygonWithHoles s = makeRectangle(0, 0, sx, sy);
  s.holes.push_back(circleRing(0, 0, 0.5 * d, segments));
  return extrudeSection(s, 0, sz);  // extrudeSection normalises the hole to CW
}

PolygonWithHoles lSection(double sx, double sy, double cx, double cy) {
  if (!(cx > 0 && cx < sx && cy > 0 && cy < sy))
    throw std::invalid_argument("L cut-out must be smaller than the block");
  const double x0 = -sx / 2, x1 = sx / 2, y0 = -sy / 2, y1 = sy / 2;
  PolygonWithHoles s;
  s.outer.vertices = {{x0, y0}, {x1, y0}, {x1, y1 - cy}, {x1 - cx, y1 - cy}, {x1 - cx, y1}, {x0, y1}};
  return s;
}

TriangleSoup lBlockMesh(double sx, double sy, double sz, double cx, double cy) {
  return extrudeSection(lSection(sx, sy, cx, cy), 0, sz);
}

TriangleSoup steppedMesh(const PolygonWithHoles& lower, const PolygonWithHoles& upper, double z_step, double z_top) {
  // Two touching solids as one soup would be non-manifold along the step, so the upper part's
  // bottom cap is merged into the lower part's top: the step face is lower top minus upper
  // footprint, built as an extrusion of lower with upper as a hole, plus upper's walls and top.
  if (!upper.holes.empty()) throw std::invalid_argument("steppedMesh: the upper section must have no hole");
  if (!(z_step > 0 && z_top > z_step)) throw std::invalid_argument("steppedMesh needs 0 < z_step < z_top");
  TriangleSoup a = extrudeSection(lower, 0, z_step);
  TriangleSoup b = extrudeSection(upper, z_step, z_top);
  // Drop the top cap of `a` and the bottom cap of `b` and re-triangulate the annulus between them.
  const PolygonWithHoles lo = normalised(lower), up = normalised(upper);
  PolygonWithHoles ring = lo;
  ring.holes.push_back(up.outer);
  validatePolygon(ring);  // upper must lie strictly inside lower
  TriangleSoup out;
  auto keep = [&](const TriangleSoup& s, double drop_z) {
    const std::size_t off = out.points.size();
    out.points.insert(out.points.end(), s.points.begin(), s.points.end());
    for (const auto& t : s.triangles) {
      if (s.points[t[0]].z() == drop_z && s.points[t[1]].z() == drop_z && s.points[t[2]].z() == drop_z) continue;
      out.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
    }
  };
  keep(a, z_step);
  keep(b, z_step);
  TriangleSoup step = extrudeSection(ring, z_step - 1.0, z_step);  // only its top cap is used
  const std::size_t off = out.points.size();
  out.points.insert(out.points.end(), step.points.begin(), step.points.end());
  for (const auto& t : step.triangles)
    if (step.points[t[0]].z() == z_step && step.points[t[1]].z() == z_step && step.points[t[2]].z() == z_step)
      out.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  return out;  // duplicate points along the step are merged by PartMesh (repair_polygon_soup)
}

}  // namespace laam
