// Watches the status of every enabled RViz display once a second and reports changes in plain
// words, so a display that cannot work (a wrong topic type, a missing frame, a broken URDF)
// shows up in the operator log.
#pragma once

#include "log_view.hpp"

#include <QObject>
#include <QString>

#include <map>

class QTimer;

namespace rviz {
class DisplayContext;
}

namespace laam_correction {

/// Polls the displays' status lists; emits a line per change and the summary when it changes.
class DisplayWatcher : public QObject {
  Q_OBJECT
 public:
  /// Idle until watch() is called.
  explicit DisplayWatcher(QObject* parent = nullptr);

  /// Starts polling `context`'s display tree (it exists only inside RViz).
  void watch(rviz::DisplayContext* context);

 Q_SIGNALS:
  /// A display went into error (with its error statuses) or works again.
  void displayEvent(laam_correction::LogSeverity severity, const QString& text);
  /// "displays: n ok, n warning(s), n error(s)", when it changes.
  void summaryChanged(const QString& summary);

 private Q_SLOTS:
  void check();

 private:
  rviz::DisplayContext* context_ = nullptr;
  QTimer* timer_ = nullptr;
  std::map<QString, int> levels_;  // display name -> last reported status level
  QString summary_;
};

}  // namespace laam_correction
