// Checks of incoming messages before any of their contents is used: the nodelets share one
// manager process, so one malformed message read past its end (a PointCloud2 whose data is
// shorter than width x height x point_step) or one exception out of a callback ends the whole
// cell. Each check returns why the message is refused ("" = fine); the callback logs it and
// drops the message. The callback guards turn an exception into a ROS_ERROR (roscpp does not
// catch exceptions from subscriber, timer or service callbacks). docs/reliability.md lists them.
#pragma once

#include <laam_correction/HeightMap.h>
#include <laam_correction/ToolPath.h>
#include <ros/console.h>
#include <ros/timer.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>

#include <boost/function.hpp>
#include <boost/shared_ptr.hpp>
#include <exception>
#include <string>
#include <type_traits>
#include <vector>

namespace laam_correction {

/// Largest number of points accepted in one PointCloud2 (an assembled scan of 40 x 40 mm at
/// 0.02 mm is 4 M points; the limit is far above it and far below what exhausts memory).
constexpr std::size_t kMaxCloudPoints = 50'000'000;

/// A PointCloud2's layout: width x height x point_step fits in data (exactly), row_step is
/// width x point_step, the point count is at most kMaxCloudPoints, big-endian is refused, and
/// each of `float32_fields` is present as one FLOAT32 inside point_step.
std::string checkPointCloud2(const sensor_msgs::PointCloud2& msg, const std::vector<std::string>& float32_fields);

/// A JointState: names non-empty and distinct, as many positions as names, velocity and effort
/// empty or as many as names, every value finite.
std::string checkJointState(const sensor_msgs::JointState& msg);

/// A ToolPath: every point and speed finite, speeds >= 0, layer_height finite and >= 0.
std::string checkToolPath(const ToolPath& msg);

/// A HeightMap: width x height == data.size() (> 0), resolution finite and > 0, origin finite,
/// every value finite (the twin and the scanner emulator ray-cast it).
std::string checkHeightMap(const HeightMap& msg);

/// Logs a callback's failure (ROS_ERROR, at most once a second per `where`, with a count of the
/// ones left out).
void reportCallbackError(const std::string& where, const std::string& why);

/// Runs f(); an exception is reported with `where` and goes no further.
template <class F>
void runGuarded(const std::string& where, F&& f) noexcept {
  try {
    f();
  } catch (const std::exception& e) {
    reportCallbackError(where, e.what());
  } catch (...) {
    reportCallbackError(where, "unknown exception");
  }
}

/// A subscriber callback that reports exceptions instead of ending the process.
template <class M, class C>
boost::function<void(const boost::shared_ptr<const M>&)> guarded(const std::string& where,
                                                                 void (C::*f)(const boost::shared_ptr<const M>&),
                                                                 C* self) {
  return [where, f, self](const boost::shared_ptr<const M>& m) { runGuarded(where, [&] { (self->*f)(m); }); };
}

/// A timer callback that reports exceptions instead of ending the process.
template <class C>
boost::function<void(const ros::TimerEvent&)> guarded(const std::string& where, void (C::*f)(const ros::TimerEvent&),
                                                      C* self) {
  return [where, f, self](const ros::TimerEvent& e) { runGuarded(where, [&] { (self->*f)(e); }); };
}

namespace detail {
template <class T, class = void>
struct HasSuccessMessage : std::false_type {};
template <class T>
struct HasSuccessMessage<T, std::void_t<decltype(T::success), decltype(T::message)>> : std::true_type {};
}  // namespace detail

/// A service callback that reports exceptions: a response with success / message fields comes
/// back with success false and the reason; any other fails the call (the client sees false).
template <class C, class Req, class Res>
boost::function<bool(Req&, Res&)> guarded(const std::string& where, bool (C::*f)(Req&, Res&), C* self) {
  return [where, f, self](Req& req, Res& res) {
    std::string why;
    try {
      return (self->*f)(req, res);
    } catch (const std::exception& e) {
      why = e.what();
    } catch (...) {
      why = "unknown exception";
    }
    reportCallbackError(where, why);
    if constexpr (detail::HasSuccessMessage<Res>::value) {
      res.success = false;
      res.message = why;
      return true;
    } else {
      return false;
    }
  };
}

}  // namespace laam_correction
