// Where a scan did not measure the surface: the places farther than a set distance (xy) from
// every scanned point. The planner keeps the laser off there (issue 13.5, docs/reliability.md).
#pragma once

#include <vector>

#include "laam_correction/geometry/cloud_filter.hpp"
#include "laam_correction/geometry/geometry_types.hpp"

namespace laam {

/// Cells of a square grid over a box whose centre has no point of `cloud` within
/// `max_distance` - cell / sqrt(2) in xy: every place outside the returned rectangles has a scan
/// point within max_distance (m). Rows of cells are merged into rectangles (CCW rings, covering
/// whole cells). cell <= 0 picks max_distance / 4. Throws std::invalid_argument for
/// max_distance <= 0 or a cell not smaller than max_distance * sqrt(2).
std::vector<Ring> unmeasuredCells(const Cloud& cloud, const Point2& box_lo, const Point2& box_hi, double max_distance,
                                  double cell = 0.0);

}  // namespace laam
