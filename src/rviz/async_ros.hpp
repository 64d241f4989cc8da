// ROS work the panel does off the GUI thread: closures on a callback queue, service calls
// and service look-ups on detached threads, results posted back through a Mailbox.
#pragma once

#include "mailbox.hpp"

#include <ros/callback_queue_interface.h>
#include <ros/service.h>

#include <atomic>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace laam_correction {

/// Runs a closure as a ros::CallbackQueue callback.
class FunctionCallback : public ros::CallbackInterface {
 public:
  /// Wraps `f`.
  explicit FunctionCallback(std::function<void()> f) : f_(std::move(f)) {}
  /// Runs the closure once.
  CallResult call() override {
    f_();
    return Success;
  }

 private:
  std::function<void()> f_;
};

/// Calls service `name` with `srv` on a detached thread (a server that never answers must not
/// hang the GUI nor RViz's exit) and posts `done(answered, srv)` through `mailbox`.
template <class Srv>
void callServiceDetached(const std::string& name, Srv srv, std::weak_ptr<Mailbox> mailbox,
                         std::function<void(bool answered, const Srv& srv)> done) {
  std::thread([name, srv, mailbox, done]() mutable {
    const bool ok = ros::service::exists(name, false) && ros::service::call(name, srv);
    if (auto m = mailbox.lock()) m->post([ok, srv, done] { done(ok, srv); });
  }).detach();
}

/// Looks `names` up once a second on a detached thread until `*stop` or ROS shuts down, and
/// posts `found(present)` each round: a master look-up can take long (or hang while the master
/// is down) and must not stall the GUI or the panel's destruction.
void pollServicesDetached(std::vector<std::string> names, std::weak_ptr<Mailbox> mailbox,
                          std::shared_ptr<std::atomic<bool>> stop,
                          std::function<void(const std::set<std::string>& present)> found);

}  // namespace laam_correction
