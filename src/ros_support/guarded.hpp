// Every ROS callback of a nodelet runs through guarded(): roscpp does not catch exceptions from
// subscriber, timer, service or action callbacks, and one that escapes ends the whole manager
// process (every nodelet of the cell, the bridge's laser-off included). A caught exception is
// logged with the callback's name; the caller decides how the request ends.
#pragma once

#include <ros/console.h>

#include <exception>

namespace laam_correction {

/// Runs f(); true if it returned, false (logged, throttled) if it threw.
template <class F>
bool guarded(const char* who, const char* what, F&& f) {
  try {
    f();
    return true;
  } catch (const std::exception& e) {
    ROS_ERROR_THROTTLE(1.0, "%s: %s failed: %s", who, what, e.what());
  } catch (...) {
    ROS_ERROR_THROTTLE(1.0, "%s: %s failed: unknown exception", who, what);
  }
  return false;
}

}  // namespace laam_correction
