// The RWS password, read at load time from a file or the environment: never on the ROS parameter
// server, in a launch file or on a command line, never logged. ROS-free (laam_core), shared by
// the bridge nodelet and the controller emulator's tool.
#pragma once

#include <string>

namespace laam {

/// The environment variable both the bridge and the emulator read.
constexpr const char* kRwsPasswordEnv = "LAAM_RWS_PASSWORD";

/// The first line of `password_file` if it is not empty (a regular file of at most 4 KiB), else
/// the environment variable `env_var` if set and not empty, else ABB's factory default
/// "robotics" (public, not a secret). Throws std::runtime_error naming the file, never its content.
std::string loadRwsPassword(const std::string& password_file, const char* env_var = kRwsPasswordEnv);

}  // namespace laam
