// Nominal layer tool paths (paper Table 1): a zigzag hatch clipped to each layer's theoretical
// cross-section with the SAME grid, segmentation and assembly as the correction planner
// (zigzagGrid anchored at the centre of the section's bounding box, segmentLine,
// assembleToolPath), so nominal and correction layers deposit along the same kind of lines.
//
// Layers: layer k (0-based) is deposited on the plane z = k*h of the workpiece frame (substrate
// top at z = 0, z up); its cross-section is the part sliced at the layer's mid-height k*h + h/2
// (partSections, as runBuild slices the layer it lays and nominalTopSurface counts it), and its
// segments run at z = k*h (the nozzle focus height, as z_tool of a correction layer).
//
// Holes: the section's holes are boundaries like the outer wall; edge_inset shrinks the section
// away from every ring (the band is symmetric about each edge, so it takes material off the hole
// side as well as the wall side), and a line that crosses a hole is switched off across it.
//
// Hatch direction: zigzagGrid's lines run along (dx, dy). Layer k uses
// hatch_angles_rad[k % size]: the section is rotated by -angle about the grid origin, hatched,
// and the path rotated back by +angle, so the lines of layer k run along (dx, dy) turned by that
// angle. The default {0, pi/2} alternates two perpendicular directions, the usual cross-hatch.
#pragma once

#include <vector>

#include "laam_correction/cad/stl_slicer.hpp"
#include "laam_correction/geometry/geometry_types.hpp"
#include "laam_correction/planner/toolpath.hpp"
#include "laam_correction/planner/zigzag.hpp"

namespace laam {

/// How the nominal layers are hatched and printed (Table 1 values by default).
struct NominalPathParams {
  ZigzagParams zigzag;           // dx: hatch interval, m (Table 1: 1 mm); dy (m) sets the slope; nl
  double layer_height = 0.0005;  // m, h (Table 1: 0.5 mm)
  double print_speed = 0.02;     // m/s, laser-on (Table 1: 20 mm/s)
  double travel_speed = 0.05;    // m/s, laser-off
  double min_on_length = 0.0;    // m, shorter laser-on pieces are travelled with the laser off
  std::vector<double> hatch_angles_rad = {0.0, 1.5707963267948966};  // rad, cycled over layers
  double edge_inset = 0.0;  // m: hatch the section shrunk by this (beam compensation: the
                            // melt pool spreads past a track's centre line, so tracks that
                            // end on or run along the wall put material beside the part);
                            // 0 = tracks up to the theoretical boundary (the paper)
  int track_stride = 1;     // 1 (paper): lines in order; s > 1: s interleaved passes
                            // (PlannerParams::track_stride): no heat build-up at turnarounds
};

/// One layer's path on the section (outer rings CCW, holes CW, as PartMesh::slice returns) at
/// height z with the hatch turned by angle_rad. Empty when the section is empty. Throws
/// InvalidPolygon for an invalid section, std::invalid_argument for bad params and
/// PlanningError when nl does not cover the section.
ToolPath nominalLayerPath(const std::vector<PolygonWithHoles>& section, double z, int layer, double angle_rad,
                          const NominalPathParams& params);

/// Base height of layer k (m).
double nominalLayerBase(int layer, double layer_height);

/// Layer `layer` of the part: sliced at nominalLayerBase(layer) + h/2, hatched with its angle.
ToolPath nominalLayer(const PartMesh& part, int layer, const NominalPathParams& params);

/// Layers first .. first+count-1, one ToolPath each.
std::vector<ToolPath> nominalLayers(const PartMesh& part, int first, int count, const NominalPathParams& params);

/// Number of layers that build the part to its top: ceil(height / h) (within 1e-9 m).
int nominalLayerCount(const PartMesh& part, double layer_height);

}  // namespace laam
