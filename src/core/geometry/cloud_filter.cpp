#include "laam_correction/geometry/cloud_filter.hpp"

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>

#include <cmath>
#include <stdexcept>

namespace laam {

Cloud::Ptr removeNonFinite(const Cloud& input, std::size_t* dropped) {
  Cloud::Ptr out(new Cloud);
  out->reserve(input.size());
  for (const auto& p : input.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out->push_back(p);
  out->is_dense = true;
  out->header = input.header;
  if (dropped) *dropped = input.size() - out->size();
  return out;
}

Cloud::Ptr voxelDownsample(const Cloud& input, double voxel_size) {
  if (!(voxel_size > 0.0)) throw std::invalid_argument("voxel size must be > 0 m");
  Cloud::Ptr out(new Cloud);
  if (input.empty()) return out;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(input.makeShared());
  const float leaf = static_cast<float>(voxel_size);
  grid.setLeafSize(leaf, leaf, leaf);
  // A 30 mm part at 0.1 mm voxels is far below PCL's int32 index limit; keep the default check.
  grid.filter(*out);
  return out;
}

Cloud::Ptr removeOutliers(const Cloud& input, int mean_k, double stddev, std::size_t* removed) {
  Cloud::Ptr out(new Cloud);
  if (mean_k <= 0 || static_cast<int>(input.size()) <= mean_k) {
    *out = input;
    if (removed) *removed = 0;
    return out;
  }
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(input.makeShared());
  sor.setMeanK(mean_k);
  sor.setStddevMulThresh(stddev);
  sor.filter(*out);
  if (removed) *removed = input.size() - out->size();
  return out;
}

Cloud::Ptr filterCloud(const Cloud& input, const FilterParams& params, FilterStats* stats) {
  FilterStats s;
  s.input = input.size();
  Cloud::Ptr finite = removeNonFinite(input, &s.non_finite);
  Cloud::Ptr down = params.voxel_size > 0.0 ? voxelDownsample(*finite, params.voxel_size) : finite;
  s.after_voxel = down->size();
  Cloud::Ptr clean = removeOutliers(*down, params.outlier_mean_k, params.outlier_stddev, &s.outliers);
  s.output = clean->size();
  if (stats) *stats = s;
  return clean;
}

}  // namespace laam
