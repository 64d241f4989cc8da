// The panel's "Log" box: time-stamped lines coloured by severity (a plain QWidget, no ROS).
#pragma once

#include <QGroupBox>

class QPlainTextEdit;

namespace laam_correction {

/// How bad a logged event is; picks the line's colour (and the rosout level in the panel).
enum class LogSeverity { Info, Warn, Error };

/// Read-only, bounded event log with the wall-clock time of each line.
class LogView : public QGroupBox {
  Q_OBJECT
 public:
  /// Builds the box; its text edit is named "log" (tests read it).
  explicit LogView(QWidget* parent = nullptr);

 public Q_SLOTS:
  /// Appends one line, HH:mm:ss-stamped and coloured by severity.
  void append(laam_correction::LogSeverity severity, const QString& text);

 private:
  QPlainTextEdit* text_ = nullptr;
};

}  // namespace laam_correction
