#include "ros_support/point_cloud_msg.hpp"

#include <pcl_conversions/pcl_conversions.h>

#include <stdexcept>

namespace laam_correction {

std::string pointCloud2LayoutError(const sensor_msgs::PointCloud2& msg, const std::vector<std::string>& float_fields) {
  const std::uint64_t width = msg.width, height = msg.height, point_step = msg.point_step, row_step = msg.row_step;
  if (height * row_step != msg.data.size())
    return "PointCloud2 data has " + std::to_string(msg.data.size()) +
           " bytes, height * row_step = " + std::to_string(height) + " * " + std::to_string(row_step);
  if (width * point_step > row_step)
    return "PointCloud2 row_step " + std::to_string(row_step) +
           " is less than width * point_step = " + std::to_string(width) + " * " + std::to_string(point_step);
  // Every field must lie inside a point (PCL maps fields by name and type, so a duplicate name
  // could be the one read).
  for (const auto& f : msg.fields) {
    static const std::uint64_t kSize[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};  // by PointField datatype 1..8
    if (f.datatype < 1 || f.datatype > 8) return "PointCloud2 field '" + f.name + "' has an unknown datatype";
    if (std::uint64_t(f.offset) + kSize[f.datatype] * f.count > point_step)
      return "PointCloud2 field '" + f.name + "' at offset " + std::to_string(f.offset) +
             " does not fit in point_step " + std::to_string(point_step);
  }
  for (const auto& name : float_fields) {
    bool found = false;
    for (const auto& f : msg.fields)
      found |= f.name == name && f.datatype == sensor_msgs::PointField::FLOAT32 && f.count >= 1;
    if (!found) return "PointCloud2 has no float32 field '" + name + "'";
  }
  return {};
}

laam::Cloud cloudFromMsg(const sensor_msgs::PointCloud2& msg) {
  const std::string error = pointCloud2LayoutError(msg);
  if (!error.empty()) throw std::invalid_argument(error);
  laam::Cloud cloud;
  pcl::fromROSMsg(msg, cloud);
  return cloud;
}

}  // namespace laam_correction
