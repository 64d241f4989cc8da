// actionlib goal handles by a plain id, so that ROS-free code (laam::ProgramRunner) can refer to
// a goal (ProgramJob::goal) without holding the handle.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>

namespace laam_correction {

/// Goal handles by id. Lock order: actionlib's server lock (held around goal / cancel callbacks)
/// before this registry's lock; handles are therefore never used or destroyed while it is held
/// (the last copy of a handle takes actionlib's lock): every access hands out a copy.
template <class GoalHandle>
class GoalRegistry {
 public:
  /// Stores `goal` under a new id (never 0) and returns the id.
  std::uint64_t add(const GoalHandle& goal) {
    std::lock_guard<std::mutex> lock(mutex_);
    goals_.emplace(next_, goal);
    return next_++;
  }
  /// A copy of the handle with this id, nullopt if there is none.
  std::optional<GoalHandle> get(std::uint64_t id) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = goals_.find(id);
    return it == goals_.end() ? std::nullopt : std::optional<GoalHandle>(it->second);
  }
  /// Removes the handle with this id and returns it (destroy it outside any lock of ours).
  std::optional<GoalHandle> take(std::uint64_t id) {
    std::optional<GoalHandle> goal;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = goals_.find(id);
    if (it == goals_.end()) return goal;
    goal = std::move(it->second);
    goals_.erase(it);
    return goal;
  }
  /// The id of `goal`, 0 if it is not registered.
  std::uint64_t find(const GoalHandle& goal) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, handle] : goals_)
      if (handle == goal) return id;
    return 0;
  }
  /// Drops every handle (outside the lock).
  void clear() {
    std::map<std::uint64_t, GoalHandle> goals;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      goals.swap(goals_);
    }
  }

 private:
  std::mutex mutex_;
  std::map<std::uint64_t, GoalHandle> goals_;
  std::uint64_t next_ = 1;
};

}  // namespace laam_correction
