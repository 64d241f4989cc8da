// A received sensor_msgs/PointCloud2 checked against its own layout before any byte of it is
// read: pcl::fromROSMsg and PointCloud2 iterators trust width, height, point_step, row_step and
// the field offsets, so a message whose data is shorter (or longer) than they say is read, or
// written, out of bounds (pcl/conversions.h, fromPCLPointCloud2).
#pragma once

#include <sensor_msgs/PointCloud2.h>

#include <string>
#include <vector>

#include "laam_correction/geometry/cloud_filter.hpp"  // laam::Cloud

namespace laam_correction {

/// Why the message's layout does not match its data ("" when it does): data.size() must be
/// height * row_step, row_step at least width * point_step, and each of `float_fields` a FLOAT32
/// field; every field must fit inside point_step.
std::string pointCloud2LayoutError(const sensor_msgs::PointCloud2& msg,
                                   const std::vector<std::string>& float_fields = {"x", "y", "z"});

/// The message's x, y, z (metres, as sent) as a core cloud; throws std::invalid_argument with
/// pointCloud2LayoutError's reason when the layout does not match the data.
laam::Cloud cloudFromMsg(const sensor_msgs::PointCloud2& msg);

}  // namespace laam_correction
