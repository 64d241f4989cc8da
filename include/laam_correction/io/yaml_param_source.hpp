// A YAML file as a key-value Source for the readers in abb/rapid/rapid_print_config.hpp (the
// concept is documented there; the ROS-parameter adapter is src/ros_support/ros_param_source.hpp):
// the top-level keys of a ROS parameter file such as config/bridge.yaml, read without ROS.
#pragma once

#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

namespace laam {

/// The top-level keys of a YAML file as a rapid_print_config.hpp Source.
class YamlParamSource {
 public:
  /// Loads `file`. Throws std::invalid_argument when the file cannot be read or parsed, or is not a mapping.
  explicit YamlParamSource(const std::string& file) : file_(file) {
    try {
      root_ = YAML::LoadFile(file);
    } catch (const YAML::Exception& e) {
      throw std::invalid_argument(file + ": " + e.what());
    }
    if (!root_.IsMap()) throw std::invalid_argument(file + ": not a mapping of parameters");
  }

  /// False when the key is absent; std::invalid_argument when it has the wrong type.
  template <class T>
  bool get(const std::string& key, T& value) const {
    const YAML::Node n = root_[key];
    if (!n) return false;
    try {
      value = n.as<T>();
    } catch (const YAML::Exception& e) {
      throw std::invalid_argument(file_ + ": " + key + " has the wrong type (" + e.what() + ")");
    }
    return true;
  }

 private:
  std::string file_;
  YAML::Node root_;
};

}  // namespace laam
