// Every ROS callback of a nodelet runs through a guard: roscpp does not catch exceptions from
// subscriber, timer, service or action callbacks, and one that escapes ends the whole manager
// process (every nodelet of the cell, the bridge's laser-off included). A caught exception is
// logged with the callback's name (throttled per name); the caller decides how the request ends.
#pragma once

#include <ros/console.h>
#include <ros/timer.h>

#include <boost/function.hpp>
#include <boost/shared_ptr.hpp>
#include <exception>
#include <string>
#include <type_traits>

namespace laam_correction {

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

/// Runs f(); true if it returned, false (reported as "who: what failed: why") if it threw.
template <class F>
bool guarded(const char* who, const char* what, F&& f) {
  bool ok = false;
  runGuarded(std::string(who) + ": " + what + " failed", [&] {
    f();
    ok = true;
  });
  return ok;
}

}  // namespace laam_correction
