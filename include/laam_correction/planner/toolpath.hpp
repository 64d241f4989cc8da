// A tool path as the robot executes it: ordered straight segments, each with the laser on
// (deposition) or off (travel). Units: metres, metres per second, workpiece frame.
#pragma once

#include <vector>

#include "laam_correction/geometry/geometry_types.hpp"

namespace laam {

/// One straight move of the TCP, laser on or off, at a given speed.
struct ToolSegment {
  Point3 start = Point3::Zero();  // m, workpiece frame
  Point3 end = Point3::Zero();    // m, workpiece frame
  bool laser_on = false;          // true: deposit along this segment
  int layer = 0;                  // index of the (correction or nominal) layer, 0-based
  double speed = 0.02;            // m/s along the segment (Table 1: 20 mm/s printing)
};

/// The ordered moves of one or more layers.
struct ToolPath {
  std::vector<ToolSegment> segments;

  /// Total length of the laser-on segments (m).
  double laserOnLength() const;  // m
  /// Total length of the laser-off (travel) segments (m).
  double laserOffLength() const;  // m
};

}  // namespace laam
