#include "ros_support/guarded.hpp"

#include <chrono>
#include <map>
#include <mutex>

namespace laam_correction {

void reportCallbackError(const std::string& where, const std::string& why) {
  static std::mutex mutex;
  struct Seen {
    std::chrono::steady_clock::time_point last;
    std::size_t left_out = 0;
  };
  static std::map<std::string, Seen> seen;
  const auto now = std::chrono::steady_clock::now();
  std::size_t left_out = 0;
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = seen.find(where);
    if (it != seen.end() && now - it->second.last < std::chrono::seconds(1)) {
      ++it->second.left_out;
      return;
    }
    Seen& s = seen[where];
    left_out = s.left_out;
    s = {now, 0};
  }
  if (left_out > 0)
    ROS_ERROR("%s: %s (and %zu more in the last second)", where.c_str(), why.c_str(), left_out);
  else
    ROS_ERROR("%s: %s", where.c_str(), why.c_str());
}

}  // namespace laam_correction
