// The panel's "Manual steps" box: scan, plan and execute a correction by hand while the cell
// is idle or paused (a plain QWidget, no ROS).
#pragma once

#include <QGroupBox>

class QPushButton;

namespace laam_correction {

/// Scan now / Plan correction / Execute correction (the last one asks for confirmation).
class ManualStepsBox : public QGroupBox {
  Q_OBJECT
 public:
  /// Builds the box; buttons "scan_now", "plan_now", "execute_correction".
  explicit ManualStepsBox(QWidget* parent = nullptr);

  /// Enables the steps; `plan_ready` (a plan is waiting) also picks Execute's tooltip.
  void setAvailable(bool scan, bool plan, bool execute, bool plan_ready);

 Q_SIGNALS:
  /// Scan now pressed.
  void scanRequested();
  /// Plan correction pressed.
  void planRequested();
  /// Execute correction pressed and confirmed (the laser goes on).
  void executeRequested();

 private Q_SLOTS:
  void onExecute();

 private:
  QPushButton* scan_ = nullptr;
  QPushButton* plan_ = nullptr;
  QPushButton* execute_ = nullptr;
};

}  // namespace laam_correction
