// laam::ToolPath <-> laam_correction/ToolPath (the nodelets' one translation of tool paths).
#pragma once

#include <geometry_msgs/Point.h>
#include <laam_correction/ToolPath.h>

#include <string>

#include "laam_correction/planner/toolpath.hpp"

namespace laam_correction {

inline geometry_msgs::Point toPointMsg(const laam::Point3& p) {
  geometry_msgs::Point m;
  m.x = p.x();
  m.y = p.y();
  m.z = p.z();
  return m;
}

inline laam::Point3 fromPointMsg(const geometry_msgs::Point& m) { return laam::Point3(m.x, m.y, m.z); }

// Segments only; header, kind, cycle and layer height are the caller's.
inline void toSegmentsMsg(const laam::ToolPath& path, ToolPath& msg) {
  msg.segments.reserve(msg.segments.size() + path.segments.size());
  for (const auto& s : path.segments) {
    ToolSegment seg;
    seg.start = toPointMsg(s.start);
    seg.end = toPointMsg(s.end);
    seg.laser_on = s.laser_on;
    seg.layer = s.layer;
    seg.speed = s.speed;
    msg.segments.push_back(seg);
  }
}

inline laam::ToolPath fromToolPathMsg(const ToolPath& msg) {
  laam::ToolPath path;
  path.segments.reserve(msg.segments.size());
  for (const auto& s : msg.segments) {
    laam::ToolSegment seg;
    seg.start = fromPointMsg(s.start);
    seg.end = fromPointMsg(s.end);
    seg.laser_on = s.laser_on;
    seg.layer = s.layer;
    seg.speed = s.speed;
    path.segments.push_back(seg);
  }
  return path;
}

}  // namespace laam_correction
