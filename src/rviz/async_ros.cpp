#include "async_ros.hpp"

#include <ros/init.h>

#include <chrono>

namespace laam_correction {

void pollServicesDetached(std::vector<std::string> names, std::weak_ptr<Mailbox> mailbox,
                          std::shared_ptr<std::atomic<bool>> stop,
                          std::function<void(const std::set<std::string>& present)> found) {
  std::thread([names = std::move(names), mailbox, stop, found] {
    while (!*stop && ros::ok()) {
      std::set<std::string> present;
      for (const auto& n : names)
        if (ros::service::exists(n, false)) present.insert(n);
      if (*stop) break;
      auto m = mailbox.lock();
      if (!m) break;
      m->post([found, present] { found(present); });
      m.reset();
      for (int i = 0; i < 10 && !*stop; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }).detach();
}

}  // namespace laam_correction
