#include "laam_correction/cad/nominal_paths.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "laam_correction/planner/correction_planner.hpp"
#include "laam_correction/planner/deposition_region.hpp"
#include "laam_correction/planner/toolpath_assembly.hpp"

namespace laam {
namespace {

// Rotation about c; multiples of 90 degrees are exact so rotated sections keep their
// axis-parallel edges bit for bit.
struct Rotation {
  double c = 1, s = 0;
  Point2 centre = Point2::Zero();
  Rotation(double angle, const Point2& centre_) : centre(centre_) {
    c = std::cos(angle);
    s = std::sin(angle);
    auto snap = [](double v) {
      return std::abs(v) < 1e-15 ? 0.0 : (std::abs(std::abs(v) - 1) < 1e-15 ? std::copysign(1.0, v) : v);
    };
    c = snap(c);
    s = snap(s);
  }
  Point2 operator()(const Point2& p) const {
    const Point2 d = p - centre;
    return centre + Point2(c * d.x() - s * d.y(), s * d.x() + c * d.y());
  }
  Rotation inverse() const {
    Rotation r(0.0, centre);
    r.c = c;
    r.s = -s;
    return r;
  }
};

Ring rotate(const Ring& r, const Rotation& rot) {
  Ring o;
  for (const auto& v : r.vertices) o.vertices.push_back(rot(v));
  return o;
}

}  // namespace

double nominalLayerBase(int layer, double layer_height) { return layer * layer_height; }

ToolPath nominalLayerPath(const std::vector<PolygonWithHoles>& section, double z, int layer, double angle_rad,
                          const NominalPathParams& params) {
  if (!(params.layer_height > 0)) throw std::invalid_argument("layer height must be > 0 m");
  if (!(params.print_speed > 0) || !(params.travel_speed > 0)) throw std::invalid_argument("speeds must be > 0 m/s");
  if (!std::isfinite(angle_rad) || !std::isfinite(z)) throw std::invalid_argument("hatch angle and z must be finite");
  if (section.empty()) return {};
  for (const auto& p : section) validatePolygon(p);

  // Grid origin at the centre of the section's box, as the correction planner anchors its grid.
  Point2 lo = section.front().outer.vertices.front(), hi = lo;
  for (const auto& p : section)
    for (const auto& v : p.outer.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  const Point2 origin = 0.5 * (lo + hi);
  const Rotation to_grid(-angle_rad, origin);
  const Rotation back = to_grid.inverse();

  if (params.track_stride < 1) throw std::invalid_argument("track stride must be >= 1");
  if (!(params.edge_inset >= 0.0) || !std::isfinite(params.edge_inset))
    throw std::invalid_argument("edge inset must be >= 0 m");
  std::vector<PolygonWithHoles> region;
  Point2 rlo = Point2::Constant(std::numeric_limits<double>::infinity()), rhi = -rlo;
  for (const auto& p : section) {
    PolygonWithHoles q;
    q.outer = rotate(p.outer, to_grid);
    for (const auto& h : p.holes) q.holes.push_back(rotate(h, to_grid));
    for (const auto& v : q.outer.vertices) {
      rlo = rlo.cwiseMin(v);
      rhi = rhi.cwiseMax(v);
    }
    if (params.edge_inset > 0.0) {
      // Shrunk section = section minus a band along its edges (exact Boolean difference).
      const PolygonWithHoles n = normalised(q);
      for (auto& r : depositionRegion(n, boundaryBand(n, params.edge_inset))) region.push_back(std::move(r));
    } else {
      region.push_back(normalised(q));
    }
  }
  if (region.empty()) return {};
  const Point2 margin = Point2::Constant(1e-4);  // lines start and end outside the section
  const ZigzagGrid grid = zigzagGrid(params.zigzag, origin, rlo - margin, rhi + margin);
  if (!grid.covers_box) {
    std::ostringstream m;
    m << "zigzag grid with nl = " << params.zigzag.nl << " and dx = " << params.zigzag.dx
      << " m does not cover the cross-section of layer " << layer << "; increase nl";
    throw PlanningError(m.str());
  }
  AssemblyParams ap;
  ap.z = z;
  ap.layer = layer;
  ap.print_speed = params.print_speed;
  ap.travel_speed = params.travel_speed;
  ap.first_forward = (layer % 2 == 0);
  ap.min_on_length = params.min_on_length;
  ToolPath path = assembleInterleaved(grid, region, ap, params.track_stride);
  for (auto& s : path.segments) {
    const Point2 a = back(s.start.head<2>()), b = back(s.end.head<2>());
    s.start.head<2>() = a;
    s.end.head<2>() = b;
  }
  return path;
}

ToolPath nominalLayer(const PartMesh& part, int layer, const NominalPathParams& params) {
  if (layer < 0) throw std::invalid_argument("layer index must be >= 0");
  if (params.hatch_angles_rad.empty()) throw std::invalid_argument("hatch_angles_rad must not be empty");
  const double z = nominalLayerBase(layer, params.layer_height);
  // The section at the layer's mid-height, as runBuild lays a layer and nominalTopSurface counts
  // it: on a taper the base section would put a layer's worth of overhang beside the part.
  SliceOptions so;
  so.side = SliceSide::Below;
  const auto section = part.slice(z + 0.5 * params.layer_height, so);
  const double angle = params.hatch_angles_rad[static_cast<std::size_t>(layer) % params.hatch_angles_rad.size()];
  return nominalLayerPath(section, z, layer, angle, params);
}

std::vector<ToolPath> nominalLayers(const PartMesh& part, int first, int count, const NominalPathParams& params) {
  std::vector<ToolPath> out;
  for (int k = first; k < first + count; ++k) out.push_back(nominalLayer(part, k, params));
  return out;
}

int nominalLayerCount(const PartMesh& part, double layer_height) {
  if (!(layer_height > 0)) throw std::invalid_argument("layer height must be > 0 m");
  const double height = part.max().z() - std::max(0.0, part.min().z());
  return std::max(0, static_cast<int>(std::ceil((height - 1e-9) / layer_height)));
}

}  // namespace laam
