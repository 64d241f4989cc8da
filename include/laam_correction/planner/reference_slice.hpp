// Step 2 (paper Fig. 8): slice the cloud with the horizontal reference plane z = z_ref of the
// workpiece frame, keep what lies above and project it onto the plane.
#pragma once

#include <vector>

#include "laam_correction/geometry/cloud_filter.hpp"
#include "laam_correction/geometry/geometry_types.hpp"

namespace laam {

/// Points with z strictly greater than z_ref, projected to (x, y). Order of the input is kept.
std::vector<Point2> sliceAbove(const Cloud& cloud, double z_ref);

}  // namespace laam
