// Step 3: DBSCAN (Ester et al. 1996) on the projected points, with a grid of eps cells (a
// nanoflann KD-tree for clouds too spread out for a dense grid).
// Textbook semantics: a core point has at least min_pts points (itself included) within eps;
// border points are within eps of a core point but not core; all others are noise.
// Labels are deterministic: clusters are numbered 0, 1, ... in the order of their first core
// point in the input, and a border point reachable from several clusters joins the one that
// reaches it first in that order.
#pragma once

#include <vector>

#include "laam_correction/geometry/geometry_types.hpp"

namespace laam {

/// DBSCAN's neighbourhood radius (m) and density threshold.
struct DbscanParams {
  double eps = 0.0008;  // m, neighbourhood radius (authors: 0.8 mm)
  int min_pts = 10;     // points within eps, itself included, for a core point (authors: 10)
};

/// A point's role in DBSCAN: noise, core or border.
enum class PointKind { Noise, Core, Border };

/// Per-point cluster labels and kinds, and the number of clusters.
struct DbscanResult {
  static constexpr int kNoise = -1;
  std::vector<int> labels;       // per input point: cluster id or kNoise
  std::vector<PointKind> kinds;  // per input point
  int cluster_count = 0;

  /// Indices of the points of one cluster (core and border), in input order.
  std::vector<int> members(int cluster, bool core_only = false) const;
};

/// Clusters the 2-D points (step 3); deterministic labels, see above.
DbscanResult dbscan(const std::vector<Point2>& points, const DbscanParams& params);

}  // namespace laam
