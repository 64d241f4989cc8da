// Test and demo parts as closed triangle meshes (metres, part frame: origin at the centre of the
// bottom face on the substrate top, z up), ready for writeStl. Every shape is a (possibly
// tapered) extrusion of a polygon with holes, so its sections are known in closed form.
#pragma once

#include <string>

#include "laam_correction/cad/stl_slicer.hpp"
#include "laam_correction/geometry/geometry_types.hpp"

namespace laam {

/// Extrudes `section` from z0 to z1 (z1 > z0). The top face is the section scaled by top_scale
/// about (0, 0), which gives a tapered part for top_scale != 1. Caps are triangulated with CGAL's
/// constrained Delaunay triangulation; normals point outwards. Throws InvalidPolygon for an
/// invalid section and std::invalid_argument for z1 <= z0 or top_scale <= 0.
TriangleSoup extrudeSection(const PolygonWithHoles& section, double z0, double z1, double top_scale = 1.0);

/// sx x sy x sz block (the paper's part is 0.030 x 0.030 x 0.016).
TriangleSoup boxMesh(double sx, double sy, double sz);
/// Frustum: bottom sx x sy, top scaled by top_scale, height sz.
TriangleSoup taperedBlockMesh(double sx, double sy, double sz, double top_scale);
/// Block with a centred rectangular through-hole hx x hy.
TriangleSoup holedBlockMesh(double sx, double sy, double sz, double hx, double hy);
/// L-shaped block: the sx x sy footprint minus its +x,+y quadrant of size cx x cy, height sz.
TriangleSoup lBlockMesh(double sx, double sy, double sz, double cx, double cy);
/// Two stacked extrusions: a base lower_section from 0 to z_step and upper_section from z_step to
/// z_top (upper_section inside lower_section): the section changes abruptly at z_step.
TriangleSoup steppedMesh(const PolygonWithHoles& lower_section, const PolygonWithHoles& upper_section, double z_step,
                         double z_top);

/// Cylinder of diameter d and height sz, its circle approximated by `segments` vertices.
TriangleSoup cylinderMesh(double d, double sz, int segments = 64);
/// Block sx x sy x sz with a centred round through-hole of diameter d (`segments` vertices).
TriangleSoup roundHoledBlockMesh(double sx, double sy, double sz, double d, int segments = 64);

/// A regular polygon of `segments` vertices (CCW) inscribed in the circle of radius r about
/// (cx, cy). Throws std::invalid_argument for r <= 0 or segments < 3.
Ring circleRing(double cx, double cy, double r, int segments);

/// The L footprint used by lBlockMesh (CCW).
PolygonWithHoles lSection(double sx, double sy, double cx, double cy);

}  // namespace laam
