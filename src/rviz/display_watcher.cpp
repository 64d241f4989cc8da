#include "display_watcher.hpp"

#include <rviz/display.h>
#include <rviz/display_context.h>
#include <rviz/display_group.h>
#include <rviz/properties/status_list.h>
#include <rviz/properties/status_property.h>

#include <QStringList>
#include <QTimer>

#include <functional>

namespace laam_correction {

DisplayWatcher::DisplayWatcher(QObject* parent) : QObject(parent), timer_(new QTimer(this)) {
  connect(timer_, &QTimer::timeout, this, &DisplayWatcher::check);
}

void DisplayWatcher::watch(rviz::DisplayContext* context) {
  context_ = context;
  timer_->start(1000);
}

void DisplayWatcher::check() {
  if (!context_) return;
  int counts[3] = {0, 0, 0};
  std::function<void(rviz::DisplayGroup*)> walk = [&](rviz::DisplayGroup* group) {
    for (int i = 0; i < group->numDisplays(); ++i) {
      rviz::Display* d = group->getDisplayAt(i);
      if (auto* sub = dynamic_cast<rviz::DisplayGroup*>(d)) walk(sub);
      if (!d->isEnabled()) continue;
      // A display adds its StatusList child only once it reports something: none means OK.
      rviz::StatusList* status = nullptr;
      for (int c = 0; c < d->numChildren() && !status; ++c) status = dynamic_cast<rviz::StatusList*>(d->childAt(c));
      const int level = status ? status->getLevel() : rviz::StatusProperty::Ok;
      ++counts[level];
      const QString name = d->getName();
      auto it = levels_.find(name);
      if (it != levels_.end() && it->second == level) continue;
      const bool was_bad = it != levels_.end() && it->second == rviz::StatusProperty::Error;
      levels_[name] = level;
      if (level == rviz::StatusProperty::Error) {
        QStringList details;
        for (int c = 0; status && c < status->numChildren(); ++c) {
          auto* child = dynamic_cast<rviz::StatusProperty*>(status->childAt(c));
          if (child && child->getLevel() == rviz::StatusProperty::Error)
            details << child->getName() + ": " + child->getValue().toString();
        }
        Q_EMIT displayEvent(LogSeverity::Error, "display '" + name + "' has an error: " + details.join("; "));
      } else if (was_bad) {
        Q_EMIT displayEvent(LogSeverity::Info, "display '" + name + "' works again");
      }
    }
  };
  walk(context_->getRootDisplayGroup());
  const QString summary =
      QString("displays: %1 ok, %2 warning(s), %3 error(s)").arg(counts[0]).arg(counts[1]).arg(counts[2]);
  if (summary != summary_) {
    summary_ = summary;
    Q_EMIT summaryChanged(summary);
  }
}

}  // namespace laam_correction
