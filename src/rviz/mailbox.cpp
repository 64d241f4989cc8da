#include "mailbox.hpp"

#include <QMetaObject>

namespace laam_correction {

void Mailbox::post(std::function<void()> f) {
  std::lock_guard<std::mutex> lock(mutex_);
  // Holding the lock while posting: close() cannot complete (and the target be deleted)
  // between the check and the post. Queued events to a deleted QObject are discarded by Qt.
  if (target_) QMetaObject::invokeMethod(target_, std::move(f), Qt::QueuedConnection);
}

void Mailbox::close() {
  std::lock_guard<std::mutex> lock(mutex_);
  target_ = nullptr;
}

bool Mailbox::open() {
  std::lock_guard<std::mutex> lock(mutex_);
  return target_ != nullptr;
}

}  // namespace laam_correction
