// The scan program over the part: passes along y (the laser line runs along x with the tool
// pointing down), side by side in x, so that the line's width covers the part. Units: m, m/s.
#pragma once

#include "laam_correction/geometry/geometry_types.hpp"
#include "laam_correction/planner/toolpath.hpp"

namespace laam {

/// How the scanner passes over the part (CellSupervisor ~scan_* parameters).
struct ScanPassParams {
  double height = 0.095;  ///< m, sensor origin above the part top (2950-50 mid-range)
  double margin = 0.008;  ///< m, run-in / run-out beyond the part along a pass
  double width = 0.040;   ///< m, part width covered by one pass (fan: 50 mm at 95 mm)
  double speed = 0.02;    ///< m/s (paper: 20 mm/s)
};

/// Throws std::invalid_argument unless width, speed and height are > 0 (the nodelet's text).
void validateScanPassParams(const ScanPassParams& params);

/// Laser-off passes over the box lo..hi at top + height, alternating direction; at least one.
ToolPath scanPasses(const Point3& lo, const Point3& hi, double top, const ScanPassParams& params);

}  // namespace laam
