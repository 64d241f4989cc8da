// CAD input (paper Sec. 2.3, "direct slicing algorithm of the CAD file"): read the part as STL,
// check that it bounds a solid, and cut it with horizontal planes into the theoretical
// cross-section of each layer, as polygons with holes.
//
// Frame and units: the part frame is the workpiece frame (origin on the substrate top, z up),
// metres. STL has no unit: readStl multiplies every coordinate by unit_scale (1.0 for a file in
// metres, 0.001 for millimetres).
//
// Binary or ASCII is decided by size, not by the first word: a binary STL is exactly
// 84 + 50 * n bytes with n the count stored at byte 80, and many exporters start a binary
// header with "solid", so a file that matches that size is read as binary whatever its header
// says. Anything else must parse as ASCII, or readStl throws StlError saying why.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "laam_correction/geometry/geometry_types.hpp"

namespace laam {

/// An STL file or mesh that cannot be used; what() is one line with the reason.
class StlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Triangles as indices into points (an STL file read as-is has 3 unique points per triangle).
struct TriangleSoup {
  std::vector<Point3> points;                         // m
  std::vector<std::array<std::size_t, 3>> triangles;  // counter-clockwise seen from outside
};

/// STL encoding: binary (80-byte header, float32 triangles) or ASCII.
enum class StlFormat { Binary, Ascii };

/// Reads a binary or ASCII STL (see above). Throws StlError for a missing, empty, truncated or
/// unparsable file and for non-finite coordinates.
TriangleSoup readStl(const std::string& path, double unit_scale = 1.0, StlFormat* detected = nullptr);

/// Writes the soup; file coordinates are point / unit_scale. For binary files `header` fills the
/// 80-byte header (truncated), for ASCII it is the solid's name. Throws StlError on I/O failure.
void writeStl(const std::string& path, const TriangleSoup& soup, StlFormat format, double unit_scale = 1.0,
              const std::string& header = "laam_correction");

/// Which side of the cutting plane a cross-section describes when the plane passes exactly
/// through vertices or horizontal faces (a layer base, the top of a step of an L-shape).
enum class SliceSide {
  Above,  // the material just above z: the section a layer deposited on plane z must fill
  Below,  // the material just below z
};

/// How PartMesh::slice treats planes through vertices and near-collinear points.
struct SliceOptions {
  SliceSide side = SliceSide::Above;
  // A plane closer than this to a vertex height is moved off it (m). STL stores float32, so a
  // vertex meant to be at k*h is only within ~1e-9 m of it.
  double snap_tolerance = 1e-7;
  // The distance the plane is moved to the chosen side of that vertex height (m); it is
  // reduced to a quarter of the gap to the next vertex height when that is smaller.
  double nudge = 2e-7;
  // Vertices closer than this to the line through their neighbours are dropped (m): the
  // slicer reports a point on every triangle edge it crosses, including diagonals of a flat side.
  double collinear_tolerance = 1e-9;
};

/// A validated closed, outward-oriented, non-self-intersecting triangle mesh with a slicer
/// (CGAL::Polygon_mesh_slicer on a CGAL::Surface_mesh). Copying is not allowed; move it.
class PartMesh {
 public:
  /// Builds the mesh from a soup: merges duplicate points, orients faces consistently and
  /// checks the solid. Throws StlError with the reason (no triangle, not a manifold, not closed,
  /// self-intersecting, zero volume).
  explicit PartMesh(const TriangleSoup& soup);
  /// Reads an STL file (readStl, coordinates times unit_scale) and builds the mesh; throws StlError.
  static PartMesh fromFile(const std::string& path, double unit_scale = 1.0);
  /// Frees the CGAL mesh and slicer.
  ~PartMesh();
  /// Moves the mesh (it is large, so never copied).
  PartMesh(PartMesh&&) noexcept;
  PartMesh& operator=(PartMesh&&) noexcept;
  /// Not copyable: move it.
  PartMesh(const PartMesh&) = delete;
  PartMesh& operator=(const PartMesh&) = delete;

  /// Cross-section at height z (m): outer rings CCW, holes CW, each polygon valid for
  /// validatePolygon; islands inside holes are polygons of their own. Empty above or below
  /// the part. Throws StlError if the cut does not close (cannot happen on a validated mesh).
  std::vector<PolygonWithHoles> slice(double z, const SliceOptions& options = {}) const;

  /// Lower corner of the bounding box (m).
  Point3 min() const;  // m, bounding box
  /// Upper corner of the bounding box (m).
  Point3 max() const;
  /// Vertices after merging duplicates.
  std::size_t vertexCount() const;
  /// Triangles of the mesh.
  std::size_t faceCount() const;
  /// Enclosed volume (m^3).
  double volume() const;  // m^3

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Nests closed rings into polygons with holes by containment: rings at even depth are outer
/// boundaries (made CCW), rings directly inside them holes (made CW), rings inside a hole start a
/// new polygon. Rings must not cross each other. Rings with fewer than 3 vertices are dropped.
std::vector<PolygonWithHoles> nestRings(const std::vector<Ring>& rings);

}  // namespace laam
