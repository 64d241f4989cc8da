#include "laam_correction/cad/stl_slicer.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_slicer.h>
#include <CGAL/Surface_mesh.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include "laam_correction/planner/deposition_region.hpp"

namespace laam {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using Slicer = CGAL::Polygon_mesh_slicer<Mesh, K>;
namespace PMP = CGAL::Polygon_mesh_processing;

std::uint32_t readU32(const unsigned char* p) {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
}

float readF32(const unsigned char* p) {
  const std::uint32_t u = readU32(p);  // STL is little-endian whatever the host is
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

void writeU32(std::ostream& out, std::uint32_t u) {
  const unsigned char b[4] = {static_cast<unsigned char>(u), static_cast<unsigned char>(u >> 8),
                              static_cast<unsigned char>(u >> 16), static_cast<unsigned char>(u >> 24)};
  out.write(reinterpret_cast<const char*>(b), 4);
}

void writeF32(std::ostream& out, double v) {
  const float f = static_cast<float>(v);
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  writeU32(out, u);
}

void addPoint(TriangleSoup& soup, double x, double y, double z, double scale, const std::string& where) {
  const Point3 p(x * scale, y * scale, z * scale);
  if (!p.allFinite()) throw StlError(where + ": non-finite vertex coordinate");
  soup.points.push_back(p);
}

TriangleSoup parseBinary(const std::string& data, double scale, const std::string& path) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  const std::uint32_t n = readU32(bytes + 80);
  TriangleSoup soup;
  soup.points.reserve(3 * std::size_t(n));
  soup.triangles.reserve(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    const unsigned char* rec = bytes + 84 + 50 * std::size_t(t) + 12;  // skip the normal
    const std::size_t first = soup.points.size();
    for (int v = 0; v < 3; ++v)
      addPoint(soup, readF32(rec + 12 * v), readF32(rec + 12 * v + 4), readF32(rec + 12 * v + 8), scale,
               path + ": triangle " + std::to_string(t));
    soup.triangles.push_back({first, first + 1, first + 2});
  }
  return soup;
}

// Whitespace tokenizer that remembers line numbers for error messages.
class Tokens {
 public:
  Tokens(const std::string& data, const std::string& path) : d_(data), path_(path) {}
  bool next(std::string& tok) {
    while (i_ < d_.size() && std::isspace(static_cast<unsigned char>(d_[i_]))) {
      if (d_[i_] == '\n') ++line_;
      ++i_;
    }
    if (i_ >= d_.size()) return false;
    const std::size_t s = i_;
    while (i_ < d_.size() && !std::isspace(static_cast<unsigned char>(d_[i_]))) ++i_;
    tok = d_.substr(s, i_ - s);
    return true;
  }
  void skipLine() {
    while (i_ < d_.size() && d_[i_] != '\n') ++i_;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw StlError(path_ + ":" + std::to_string(line_) + ": malformed ASCII STL: " + what);
  }
  std::string expectAny() {
    std::string t;
    if (!next(t)) fail("unexpected end of file (truncated?)");
    return t;
  }
  void expect(const char* word) {
    const std::string t = expectAny();
    if (!equalsNoCase(t, word)) fail(std::string("expected '") + word + "', found '" + t + "'");
  }
  double number() {
    const std::string t = expectAny();
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size() || t.empty()) fail("expected a number, found '" + t + "'");
    return v;
  }
  static bool equalsNoCase(const std::string& a, const char* b) {
    const std::size_t n = std::strlen(b);
    if (a.size() != n) return false;
    for (std::size_t k = 0; k < n; ++k)
      if (std::tolower(static_cast<unsigned char>(a[k])) != b[k]) return false;
    return true;
  }

 private:
  const std::string& d_;
  std::string path_;
  std::size_t i_ = 0;
  int line_ = 1;
};

TriangleSoup parseAscii(const std::string& data, double scale, const std::string& path) {
  Tokens tk(data, path);
  tk.expect("solid");
  tk.skipLine();  // the solid's name may contain spaces
  TriangleSoup soup;
  for (;;) {
    const std::string t = tk.expectAny();
    if (Tokens::equalsNoCase(t, "endsolid")) break;
    if (!Tokens::equalsNoCase(t, "facet")) tk.fail("expected 'facet' or 'endsolid', found '" + t + "'");
    tk.expect("normal");
    for (int k = 0; k < 3; ++k) tk.number();  // recomputed from the vertices; exporters disagree on it
    tk.expect("outer");
    tk.expect("loop");
    const std::size_t first = soup.points.size();
    for (int v = 0; v < 3; ++v) {
      tk.expect("vertex");
      const double x = tk.number(), y = tk.number(), z = tk.number();
      addPoint(soup, x, y, z, scale, path + ": facet " + std::to_string(soup.triangles.size()));
    }
    tk.expect("endloop");
    tk.expect("endfacet");
    soup.triangles.push_back({first, first + 1, first + 2});
  }
  return soup;
}

std::string readWholeFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw StlError(path + ": cannot open the STL file");
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw StlError(path + ": read error");
  return ss.str();
}

bool startsWithSolid(const std::string& data) {
  std::size_t i = 0;
  while (i < data.size() && std::isspace(static_cast<unsigned char>(data[i]))) ++i;
  return data.size() - i >= 5 && Tokens::equalsNoCase(data.substr(i, 5), "solid");
}

// Drops repeated and collinear vertices of a closed ring (cyclically).
Ring simplifyRing(std::vector<Point2> v, double tol) {
  bool changed = true;
  while (changed && v.size() >= 3) {
    changed = false;
    for (std::size_t i = 0; i < v.size() && v.size() >= 3; ++i) {
      const Point2& a = v[(i + v.size() - 1) % v.size()];
      const Point2& b = v[i];
      const Point2& c = v[(i + 1) % v.size()];
      const Point2 ac = c - a;
      const double len = ac.norm();
      const double dist = len > 0 ? std::abs(ac.x() * (b - a).y() - ac.y() * (b - a).x()) / len : (b - a).norm();
      if ((b - a).norm() <= tol || dist <= tol) {
        v.erase(v.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        --i;  // re-test the vertex now at i (unsigned wrap from 0 is undone by ++i)
      }
    }
  }
  Ring r;
  if (v.size() >= 3) r.vertices = std::move(v);
  return r;
}

}  // namespace

TriangleSoup readStl(const std::string& path, double unit_scale, StlFormat* detected) {
  if (!(unit_scale > 0) || !std::isfinite(unit_scale)) throw StlError("STL unit scale must be > 0");
  const std::string data = readWholeFile(path);
  if (data.empty()) throw StlError(path + ": the STL file is empty");
  TriangleSoup soup;
  StlFormat format;
  std::uint64_t expected = 0;
  if (data.size() >= 84) expected = 84 + 50ull * readU32(reinterpret_cast<const unsigned char*>(data.data()) + 80);
  if (data.size() >= 84 && data.size() == expected) {
    format = StlFormat::Binary;
    soup = parseBinary(data, unit_scale, path);
  } else if (startsWithSolid(data)) {
    format = StlFormat::Ascii;
    try {
      soup = parseAscii(data, unit_scale, path);
    } catch (const StlError& e) {
      if (data.size() >= 84)  // a binary file whose header starts with "solid" but whose size is wrong
        throw StlError(std::string(e.what()) + " (nor is it a binary STL: " + std::to_string(data.size()) +
                       " bytes, while the triangle count at byte 80 needs " + std::to_string(expected) + ")");
      throw;
    }
  } else {
    std::ostringstream m;
    m << path << ": not an STL file: it does not start with 'solid' (ASCII), and as binary its " << data.size()
      << " bytes do not match the " << (data.size() >= 84 ? std::to_string(expected) : std::string("84+"))
      << " bytes the triangle count at byte 80 needs (truncated or not STL)";
    throw StlError(m.str());
  }
  if (soup.triangles.empty()) throw StlError(path + ": the STL file holds no triangle");
  if (detected) *detected = format;
  return soup;
}

void writeStl(const std::string& path, const TriangleSoup& soup, StlFormat format, double unit_scale,
              const std::string& header) {
  if (!(unit_scale > 0)) throw StlError("STL unit scale must be > 0");
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw StlError(path + ": cannot open for writing");
  auto normal = [&](const std::array<std::size_t, 3>& t) {
    const Point3 n = (soup.points[t[1]] - soup.points[t[0]]).cross(soup.points[t[2]] - soup.points[t[0]]);
    return n.norm() > 0 ? Point3(n.normalized()) : Point3(Point3::Zero());
  };
  for (const auto& t : soup.triangles)
    for (std::size_t i : t)
      if (i >= soup.points.size())
        throw StlError("triangle refers to point " + std::to_string(i) + " which does not exist");
  if (format == StlFormat::Binary) {
    char h[80] = {};
    std::memcpy(h, header.data(), std::min<std::size_t>(80, header.size()));
    out.write(h, 80);
    writeU32(out, static_cast<std::uint32_t>(soup.triangles.size()));
    for (const auto& t : soup.triangles) {
      const Point3 n = normal(t);
      for (int k = 0; k < 3; ++k) writeF32(out, n[k]);
      for (std::size_t i : t)
        for (int k = 0; k < 3; ++k) writeF32(out, soup.points[i][k] / unit_scale);
      const char attr[2] = {0, 0};
      out.write(attr, 2);
    }
  } else {
    out.precision(9);  // float32 round trip
    out << "solid " << header << "\n";
    for (const auto& t : soup.triangles) {
      const Point3 n = normal(t);
      out << "  facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n    outer loop\n";
      for (std::size_t i : t) {
        const Point3 p = soup.points[i] / unit_scale;
        out << "      vertex " << p.x() << " " << p.y() << " " << p.z() << "\n";
      }
      out << "    endloop\n  endfacet\n";
    }
    out << "endsolid " << header << "\n";
  }
  out.close();
  if (!out) throw StlError(path + ": write failed");
}

struct PartMesh::Impl {
  Mesh mesh;
  std::unique_ptr<Slicer> slicer;  // holds a reference to mesh and its AABB tree
  std::vector<double> levels;      // sorted distinct vertex heights, m
  Point3 lo, hi;
  double volume = 0.0;
};

PartMesh::PartMesh(const TriangleSoup& soup) : impl_(std::make_unique<Impl>()) {
  if (soup.triangles.empty()) throw StlError("the mesh has no triangle");
  std::vector<K::Point_3> pts;
  pts.reserve(soup.points.size());
  for (const auto& p : soup.points) pts.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::vector<std::size_t>> polys;
  for (const auto& t : soup.triangles) {
    for (std::size_t i : t)
      if (i >= pts.size()) throw StlError("triangle refers to point " + std::to_string(i) + " which does not exist");
    polys.push_back({t[0], t[1], t[2]});
  }
  // STL is a triangle soup: merge identical points, drop degenerate and duplicate triangles.
  PMP::repair_polygon_soup(pts, polys);
  if (polys.empty()) throw StlError("the mesh has only degenerate triangles");
  if (!PMP::orient_polygon_soup(pts, polys))
    throw StlError(
        "the mesh is not a manifold (an edge is shared by more than two triangles or a vertex joins separate fans)");
  Mesh& mesh = impl_->mesh;
  PMP::polygon_soup_to_polygon_mesh(pts, polys, mesh);
  if (!CGAL::is_triangle_mesh(mesh)) throw StlError("the mesh is not a triangle mesh");
  if (!CGAL::is_closed(mesh)) {
    std::size_t border = 0;
    for (auto h : mesh.halfedges())
      if (mesh.is_border(h)) ++border;
    throw StlError("the mesh is not closed (" + std::to_string(border) +
                   " border edges): it does not bound a solid, so it has no cross-section");
  }
  if (PMP::does_self_intersect(mesh)) throw StlError("the mesh intersects itself");
  PMP::orient_to_bound_a_volume(mesh);  // outward normals, nested shells inward
  impl_->volume = CGAL::to_double(PMP::volume(mesh));
  if (!(impl_->volume > 0)) throw StlError("the mesh encloses no volume");

  impl_->lo = Point3::Constant(std::numeric_limits<double>::infinity());
  impl_->hi = -impl_->lo;
  for (auto v : mesh.vertices()) {
    const Point3 p(mesh.point(v).x(), mesh.point(v).y(), mesh.point(v).z());
    impl_->lo = impl_->lo.cwiseMin(p);
    impl_->hi = impl_->hi.cwiseMax(p);
    impl_->levels.push_back(p.z());
  }
  std::sort(impl_->levels.begin(), impl_->levels.end());
  impl_->levels.erase(std::unique(impl_->levels.begin(), impl_->levels.end()), impl_->levels.end());
  impl_->slicer = std::make_unique<Slicer>(mesh);
}

PartMesh PartMesh::fromFile(const std::string& path, double unit_scale) {
  const TriangleSoup soup = readStl(path, unit_scale);
  try {
    return PartMesh(soup);
  } catch (const StlError& e) {
    throw StlError(path + ": " + e.what());
  }
}

PartMesh::~PartMesh() = default;
PartMesh::PartMesh(PartMesh&&) noexcept = default;
PartMesh& PartMesh::operator=(PartMesh&&) noexcept = default;

Point3 PartMesh::min() const { return impl_->lo; }
Point3 PartMesh::max() const { return impl_->hi; }
std::size_t PartMesh::vertexCount() const { return impl_->mesh.number_of_vertices(); }
std::size_t PartMesh::faceCount() const { return impl_->mesh.number_of_faces(); }
double PartMesh::volume() const { return impl_->volume; }

std::vector<PolygonWithHoles> PartMesh::slice(double z, const SliceOptions& o) const {
  if (!std::isfinite(z)) throw StlError("slice height must be finite");
  // A plane through a vertex or along a horizontal face is ambiguous (the slicer reports the
  // face's boundary, or a degenerate touch): move it just off that height to the requested side.
  const auto& lv = impl_->levels;
  double zc = z;
  auto it = std::lower_bound(lv.begin(), lv.end(), z);
  std::size_t near = lv.size();
  if (it != lv.end() && *it - z <= o.snap_tolerance) near = static_cast<std::size_t>(it - lv.begin());
  if (it != lv.begin() && z - *(it - 1) <= o.snap_tolerance && (near == lv.size() || z - *(it - 1) < *it - z))
    near = static_cast<std::size_t>(it - lv.begin()) - 1;
  if (near < lv.size()) {
    const bool up = o.side == SliceSide::Above;
    double gap = std::numeric_limits<double>::infinity();
    if (up && near + 1 < lv.size()) gap = lv[near + 1] - lv[near];
    if (!up && near > 0) gap = lv[near] - lv[near - 1];
    const double d = std::min(o.nudge, 0.25 * gap);
    zc = lv[near] + (up ? d : -d);
  }
  if (zc < impl_->lo.z() || zc > impl_->hi.z()) return {};

  std::vector<std::vector<K::Point_3>> polylines;
  (*impl_->slicer)(K::Plane_3(0, 0, 1, -zc), std::back_inserter(polylines));
  std::vector<Ring> rings;
  for (const auto& pl : polylines) {
    if (pl.size() < 2 || pl.front() != pl.back()) {
      std::ostringstream m;
      m << "the section at z = " << z << " m has an open polyline (the mesh is not closed there)";
      throw StlError(m.str());
    }
    std::vector<Point2> v;
    for (std::size_t i = 0; i + 1 < pl.size(); ++i) v.emplace_back(pl[i].x(), pl[i].y());
    Ring r = simplifyRing(std::move(v), o.collinear_tolerance);
    if (r.vertices.size() >= 3) rings.push_back(std::move(r));
  }
  std::vector<PolygonWithHoles> out = nestRings(rings);
  for (const auto& p : out) {
    try {
      validatePolygon(p);
    } catch (const InvalidPolygon& e) {
      std::ostringstream m;
      m << "the section at z = " << z << " m is not a valid polygon: " << e.what();
      throw StlError(m.str());
    }
  }
  return out;
}

std::vector<PolygonWithHoles> nestRings(const std::vector<Ring>& rings_in) {
  std::vector<Ring> rings;
  for (const Ring& r : rings_in)
    if (r.vertices.size() >= 3) rings.push_back(r);
  const std::size_t n = rings.size();
  std::vector<double> a(n);
  std::vector<std::vector<K::Point_2>> cg(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = std::abs(signedArea(rings[i]));
    for (const auto& v : rings[i].vertices) cg[i].emplace_back(v.x(), v.y());
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return a[x] > a[y]; });

  // A ring can only lie inside a larger one; the smallest container is its parent.
  std::vector<int> depth(n, 0), parent(n, -1), poly_of(n, -1);
  std::vector<PolygonWithHoles> out;
  for (std::size_t oi = 0; oi < n; ++oi) {
    const std::size_t i = order[oi];
    for (std::size_t oj = 0; oj < oi; ++oj) {
      const std::size_t j = order[oj];
      CGAL::Bounded_side side = CGAL::ON_BOUNDARY;
      for (const auto& p : cg[i]) {  // a vertex not on ring j decides (rings do not cross)
        side = CGAL::bounded_side_2(cg[j].begin(), cg[j].end(), p, K());
        if (side != CGAL::ON_BOUNDARY) break;
      }
      if (side == CGAL::ON_BOUNDED_SIDE) {
        ++depth[i];
        parent[i] = static_cast<int>(j);  // later in `order` = smaller
      }
    }
    if (depth[i] % 2 == 0) {
      poly_of[i] = static_cast<int>(out.size());
      out.push_back({rings[i], {}});
    } else {
      out[static_cast<std::size_t>(poly_of[static_cast<std::size_t>(parent[i])])].holes.push_back(rings[i]);
    }
  }
  for (auto& p : out) p = normalised(p);
  return out;
}

}  // namespace laam
