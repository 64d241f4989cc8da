// The print program's options as config/bridge.yaml names them, read from any key-value source:
// ROS parameters in the RapidBridge nodelet, the YAML file itself in laam_experiment and the
// tests. One reader, so the offline experiment and the cell cannot read the same file
// differently. ROS-free (header-only template).
//
// The key-value Source concept (the one description; the adapters point here):
//   bool get(const std::string& key, T& value)   for T = double, std::string, std::vector<double>
//   * key absent: returns false and leaves `value` alone (the option keeps its default);
//   * key present with the right type: stores it in `value`, returns true;
//   * key present with the wrong type: throws std::invalid_argument naming the key.
// Keys are the top-level names of config/bridge.yaml. Adapters: laam::YamlParamSource
// (io/yaml_param_source.hpp, the file itself, no ROS) and laam_correction::RosParamSource
// (src/ros_support/ros_param_source.hpp, a NodeHandle's private parameters).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "laam_correction/abb/rapid/rapid_writer.hpp"

namespace laam {

/// [x, y, z] (finite numbers); `fallback` when the key is absent.
template <class Source>
Eigen::Vector3d readVector3(Source& src, const std::string& key, const Eigen::Vector3d& fallback,
                            const std::string& who) {
  std::vector<double> v;
  if (!src.get(key, v)) return fallback;
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    throw std::invalid_argument(who + ": " + key + " needs 3 finite numbers [x, y, z]");
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

/// Unit quaternion in ROS order [x, y, z, w]; normalised, a zero quaternion is refused.
template <class Source>
Eigen::Quaterniond readQuaternion(Source& src, const std::string& key, const Eigen::Quaterniond& fallback,
                                  const std::string& who) {
  std::vector<double> v;
  if (!src.get(key, v)) return fallback;
  const double n = v.size() == 4 ? std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]) : 0.0;
  if (v.size() != 4 || !std::isfinite(n) || n < 1e-6)
    throw std::invalid_argument(who + ": " + key + " needs a non-zero quaternion [x, y, z, w]");
  return Eigen::Quaterniond(v[3] / n, v[0] / n, v[1] / n, v[2] / n);
}

/// A scalar or string; unchanged when the key is absent.
template <class Source, class T>
void readScalar(Source& src, const std::string& key, T& value) {
  T v = value;
  if (src.get(key, v)) value = v;
}

/// Reads into `o` the print options config/bridge.yaml carries (units there: m, s, kg, kg m^2;
//// quaternions [x, y, z, w]); absent keys leave `o` as it is. `who` prefixes error messages.
/// Throws std::invalid_argument for a malformed value or an unknown laser_switching.
template <class Source>
void readRapidPrintOptions(Source& src, RapidPrintOptions& o, const std::string& who) {
  readScalar(src, "travel_speed", o.travel_speed);        // m/s
  readScalar(src, "approach_height", o.approach_height);  // m
  readScalar(src, "retract_height", o.retract_height);    // m
  readScalar(src, "laser_on_lag", o.laser_on_lag);        // s
  readScalar(src, "laser_off_lag", o.laser_off_lag);      // s
  readScalar(src, "laser_output", o.laser_output);
  // "trigger": TriggL switches at path positions, flying track ends; "fine_points": SetDO at
  // standstill, a fine point and a dwell at both track ends (docs/rapid.md).
  std::string switching =
      o.laser_switching == RapidPrintOptions::LaserSwitching::FinePoints ? "fine_points" : "trigger";
  readScalar(src, "laser_switching", switching);
  if (switching == "fine_points")
    o.laser_switching = RapidPrintOptions::LaserSwitching::FinePoints;
  else if (switching == "trigger")
    o.laser_switching = RapidPrintOptions::LaserSwitching::Trigger;
  else
    throw std::invalid_argument(who + ": laser_switching must be 'trigger' or 'fine_points', not '" + switching + "'");
  readScalar(src, "fine_point_dwell", o.fine_point_dwell);  // s
  // Tool and work object (ABB conventions: positions in ABB's tool0, z = flange normal).
  o.tool.head_offset = readVector3(src, "tool_offset", o.tool.head_offset, who);  // m
  readScalar(src, "tool_standoff", o.tool.standoff);                              // m
  o.tool.orientation = readQuaternion(src, "tool_orientation", o.tool.orientation, who);
  readScalar(src, "tool_mass", o.tool.mass);                                               // kg
  o.tool.centre_of_gravity = readVector3(src, "tool_cog", o.tool.centre_of_gravity, who);  // m, ABB tool0
  o.tool.inertia = readVector3(src, "tool_inertia", o.tool.inertia, who);                  // kg m^2
  o.wobj.oframe.position = readVector3(src, "wobj_oframe", o.wobj.oframe.position, who);   // m
  o.wobj.oframe.orientation = readQuaternion(src, "wobj_oframe_orientation", o.wobj.oframe.orientation, who);
  readScalar(src, "wobj_ufmec", o.wobj.ufmec);
}

}  // namespace laam
