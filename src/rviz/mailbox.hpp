// Closures from worker threads to the GUI thread, dropped once the receiver is gone
// (Qt only, no ROS).
#pragma once

#include <QObject>

#include <functional>
#include <mutex>

namespace laam_correction {

/// Posts closures to a QObject's thread; close() makes later posts no-ops.
class Mailbox {
 public:
  /// Posts to `target`'s thread (queued).
  explicit Mailbox(QObject* target) : target_(target) {}
  /// Queues `f` to run on the target's thread, unless closed.
  void post(std::function<void()> f);
  /// Drops every later post (call before the target is deleted).
  void close();
  /// Whether posts still reach the target.
  bool open();

 private:
  std::mutex mutex_;
  QObject* target_;
};

}  // namespace laam_correction
