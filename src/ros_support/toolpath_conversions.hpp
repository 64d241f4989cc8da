// Superseded by msg_conversions.hpp (same functions); kept only until rapid_bridge_nodelet.cpp
// includes "ros_support/msg_conversions.hpp" instead. Delete at the merge.
#pragma once

#include "ros_support/msg_conversions.hpp"
