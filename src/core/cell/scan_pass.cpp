#include "laam_correction/cell/scan_pass.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace laam {

void validateScanPassParams(const ScanPassParams& p) {
  if (!(p.width > 0) || !(p.speed > 0) || !(p.height > 0))
    throw std::invalid_argument("CellSupervisor: ~scan_width, ~scan_speed and ~scan_height must be > 0");
}

ToolPath scanPasses(const Point3& lo, const Point3& hi, double top, const ScanPassParams& p) {
  const double width = hi.x() - lo.x();
  const int passes = std::max(1, static_cast<int>(std::ceil(width / p.width - 1e-9)));
  ToolPath path;
  const double z = top + p.height;
  for (int k = 0; k < passes; ++k) {
    const double x = lo.x() + (k + 0.5) * width / passes;
    const bool forward = k % 2 == 0;
    ToolSegment s;
    s.start = Point3(x, forward ? lo.y() - p.margin : hi.y() + p.margin, z);
    s.end = Point3(x, forward ? hi.y() + p.margin : lo.y() - p.margin, z);
    s.laser_on = false;
    s.speed = p.speed;
    path.segments.push_back(s);
  }
  return path;
}

}  // namespace laam
