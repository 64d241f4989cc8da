// Synthetic scanned surfaces for examples, tests and benchmarks: a rectangular part top with
// a saddle (raised corners and edges, as the paper's uncorrected block), Gaussian bulges and
// measurement noise. Metres, workpiece frame.
#pragma once

#include <cstdint>
#include <vector>

#include "laam_correction/geometry/cloud_filter.hpp"
#include "laam_correction/geometry/geometry_types.hpp"

namespace laam {

/// A Gaussian bulge (height > 0) or dent (< 0) on the synthetic surface, m.
struct Bump {
  double x = 0, y = 0;   // m, centre
  double height = 0;     // m, positive: bulge, negative: dent
  double sigma = 0.002;  // m, Gaussian radius
};

/// A synthetic part top: size, saddle, bumps, sampling and noise (m).
struct SyntheticSurfaceParams {
  double size_x = 0.030, size_y = 0.030;  // m, part top
  double base_z = 0.0;                    // m, nominal surface height
  double saddle = 0.0;                    // m, corner rise of z = saddle * (u^2 + v^2)/2, u,v in [-1,1]
  std::vector<Bump> bumps;
  double noise_sigma = 0.000004;       // m, sensor noise (4 um reference resolution)
  int points_x = 300, points_y = 300;  // grid of samples (jittered)
  std::uint32_t seed = 1;
};

/// Samples the synthetic surface on a grid with Gaussian noise (x y z, m).
Cloud::Ptr syntheticSurface(const SyntheticSurfaceParams& params);

/// The same surface, keeping only the samples inside the cross-section (a part top cut free of
/// the substrate, e.g. non-convex with holes): the large-format benchmark's input.
Cloud::Ptr syntheticSurface(const SyntheticSurfaceParams& params, const PolygonWithHoles& section);

}  // namespace laam
