// A tool path as the robot executes it: ordered straight segments, each with the laser on
// (deposition) or off (travel). Units: metres, metres per second, workpiece frame.
#pragma once

#include <vector>

#include "laam_correction/geometry/geometry_types.hpp"

namespace laam {

struct ToolSegment {
  Point3 start = Point3::Zero();  // m, workpiece frame
  Point3 end = Point3::Zero();    // m, workpiece frame
  bool laser_on = false;          // true: deposit along this segment
  int layer = 0;                  // index of the (correction or nominal) layer, 0-based
  double speed = 0.02;            // m/s along the segment (Table 1: 20 mm/s printing)
};

struct ToolPath {
  std::vector<ToolSegment> segments;

  double laserOnLength() const;   // m
  double laserOffLength() const;  // m
};

}  // namespace laam
