// Plain value types shared by every stage of the correction pipeline.
// All lengths are metres in the workpiece frame (REP-103), z up.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace laam {

/// A point in the plane (x, y), m.
using Point2 = Eigen::Vector2d;
/// A point in space (x, y, z), m.
using Point3 = Eigen::Vector3d;

/// pi. Angles are radians everywhere except in RAPID and on the EGM wire (degrees).
constexpr double kPi = 3.14159265358979323846;
/// One degree in radians.
constexpr double kDeg = kPi / 180.0;
/// One radian in degrees (180 / pi, not 1 / kDeg: the same double as the old copies).
constexpr double kRadToDeg = 180.0 / kPi;

/// A closed ring of vertices; the closing vertex is NOT repeated.
/// Outer boundaries are counter-clockwise, holes clockwise (CGAL's convention).
struct Ring {
  std::vector<Point2> vertices;
};

/// A polygon: one CCW outer ring and any number of CW holes.
struct PolygonWithHoles {
  Ring outer;
  std::vector<Ring> holes;
};

/// Signed area of a ring (positive for CCW), m^2.
double signedArea(const Ring& ring);
/// Area of outer minus holes, m^2.
double area(const PolygonWithHoles& polygon);
/// Sum of area() over the polygons, m^2.
double area(const std::vector<PolygonWithHoles>& polygons);

/// Axis-aligned rectangle centred at (cx, cy), size (sx, sy), as a CCW polygon without holes.
PolygonWithHoles makeRectangle(double cx, double cy, double sx, double sy);

}  // namespace laam
