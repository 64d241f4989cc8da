#include "laam_correction/report/scan_volume_error.hpp"

#include <cmath>
#include <stdexcept>

#include "laam_correction/geometry/section_query.hpp"

namespace laam {

namespace {

template <class PointT>
ScanVolumeError measure(const pcl::PointCloud<PointT>& scan, const std::vector<PolygonWithHoles>& footprint,
                        double top) {
  ScanVolumeError r;
  r.footprint_area = area(footprint);
  if (!(r.footprint_area > 0) || !std::isfinite(r.footprint_area))
    throw std::invalid_argument("scan volume error: the footprint has no area");
  if (!std::isfinite(top)) throw std::invalid_argument("scan volume error: non-finite nominal height");
  const SectionQuery inside(footprint);
  double sum_abs = 0.0, sum_z = 0.0;
  for (const PointT& p : scan.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !inside.contains(p.x, p.y)) continue;
    sum_abs += std::abs(double(p.z) - top);
    sum_z += p.z;
    ++r.points_inside;
  }
  if (r.points_inside == 0)
    throw std::invalid_argument("scan volume error: no scan point inside the nominal footprint");
  r.area_per_point = r.footprint_area / double(r.points_inside);
  r.volume = sum_abs * r.area_per_point;
  r.mean_height = sum_z / double(r.points_inside);
  return r;
}

}  // namespace

ScanVolumeError scanVolumeError(const Cloud& scan, const std::vector<PolygonWithHoles>& footprint, double top) {
  return measure(scan, footprint, top);
}

ScanVolumeError scanVolumeError(const ScanCloud& scan, const std::vector<PolygonWithHoles>& footprint, double top) {
  return measure(scan, footprint, top);
}

}  // namespace laam
