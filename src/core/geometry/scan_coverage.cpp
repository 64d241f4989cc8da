#include "laam_correction/geometry/scan_coverage.hpp"

#include <pcl/kdtree/kdtree_flann.h>

#include <cmath>
#include <stdexcept>

namespace laam {

std::vector<Ring> unmeasuredCells(const Cloud& cloud, const Point2& box_lo, const Point2& box_hi, double max_distance,
                                  double cell) {
  if (!(max_distance > 0.0) || !std::isfinite(max_distance))
    throw std::invalid_argument("unmeasured distance must be > 0 m");
  if (!(cell > 0.0)) cell = 0.25 * max_distance;
  // A cell counts as measured when its centre has a point within this radius: then every
  // place in the cell (at most cell / sqrt(2) from its centre) has one within max_distance.
  const double radius = max_distance - cell / std::sqrt(2.0);
  if (!(radius > 0.0)) throw std::invalid_argument("coverage cell must be smaller than max_distance * sqrt(2)");
  const int cols = std::max(1, static_cast<int>(std::ceil((box_hi.x() - box_lo.x()) / cell)));
  const int rows = std::max(1, static_cast<int>(std::ceil((box_hi.y() - box_lo.y()) / cell)));

  // The distance is taken in the plane: a 2D tree on the projected finite points (PCL's FLANN).
  Cloud::Ptr flat(new Cloud);
  flat->points.reserve(cloud.size());
  for (const auto& p : cloud.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) flat->points.emplace_back(p.x, p.y, 0.0f);
  flat->width = static_cast<std::uint32_t>(flat->points.size());
  flat->height = 1;

  auto cellRect = [&](int c0, int c1, int r0, int r1) {
    const Point2 lo = box_lo + Point2(c0 * cell, r0 * cell), hi = box_lo + Point2(c1 * cell, r1 * cell);
    return Ring{{lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}}};
  };
  std::vector<Ring> out;
  if (flat->points.empty()) {
    out.push_back(cellRect(0, cols, 0, rows));
    return out;
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(flat);
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  // Runs of unmeasured cells per row; a run identical to the one below it extends that
  // rectangle instead of adding one (fewer rings for the Boolean operations downstream).
  struct Run {
    int c0, c1, r0, r1;
  };
  std::vector<Run> open, next;
  auto flush = [&](const Run& r) { out.push_back(cellRect(r.c0, r.c1, r.r0, r.r1)); };
  for (int r = 0; r < rows; ++r) {
    next.clear();
    int start = -1;
    for (int c = 0; c <= cols; ++c) {
      bool unmeasured = false;
      if (c < cols) {
        const pcl::PointXYZ q(static_cast<float>(box_lo.x() + (c + 0.5) * cell),
                              static_cast<float>(box_lo.y() + (r + 0.5) * cell), 0.0f);
        unmeasured = tree.nearestKSearch(q, 1, idx, d2) < 1 || std::sqrt(static_cast<double>(d2[0])) > radius;
      }
      if (unmeasured && start < 0) start = c;
      if (!unmeasured && start >= 0) {
        Run run{start, c, r, r + 1};
        for (auto it = open.begin(); it != open.end(); ++it)
          if (it->c0 == start && it->c1 == c && it->r1 == r) {
            run.r0 = it->r0;
            open.erase(it);
            break;
          }
        next.push_back(run);
        start = -1;
      }
    }
    for (const Run& o : open) flush(o);
    open.swap(next);
  }
  for (const Run& o : open) flush(o);
  return out;
}

}  // namespace laam
