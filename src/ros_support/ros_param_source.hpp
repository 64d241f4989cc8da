// ROS parameters as a key-value source for the readers in rapid_print_config.hpp (the Source
// concept is documented there; the YAML-file adapter is io/yaml_param_source.hpp).
#pragma once

#include <ros/node_handle.h>

#include <stdexcept>
#include <string>

namespace laam_correction {

/// A NodeHandle's parameters as a rapid_print_config.hpp Source: an absent key keeps the
/// default, a key of the wrong type is an error (not silently the default).
struct RosParamSource {
  ros::NodeHandle& nh;
  std::string who;  ///< prefixes the error, e.g. "RapidBridge"

  /// False when `key` is absent; std::invalid_argument when it has the wrong type.
  template <class T>
  bool get(const std::string& key, T& value) {
    if (!nh.hasParam(key)) return false;
    if (!nh.getParam(key, value))
      throw std::invalid_argument(who + ": ~" + key + " has the wrong type (see config/bridge.yaml)");
    return true;
  }
};

}  // namespace laam_correction
