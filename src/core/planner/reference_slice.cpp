#include "laam_correction/planner/reference_slice.hpp"

namespace laam {

std::vector<Point2> sliceAbove(const Cloud& cloud, double z_ref) {
  std::vector<Point2> out;
  for (const auto& p : cloud.points)
    if (static_cast<double>(p.z) > z_ref) out.emplace_back(p.x, p.y);
  return out;
}

}  // namespace laam
