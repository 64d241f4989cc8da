// The panel's "Cell" box: supervisor, planner, robot controller and laser at a glance
// (a plain QWidget, no ROS; the panel feeds it).
#pragma once

#include <QGroupBox>

class QLabel;

namespace laam_correction {

/// Read-only status lines of the cell's programs and the laser output.
class CellStatusView : public QGroupBox {
  Q_OBJECT
 public:
  /// Builds the box; labels "supervisor" and "laser" are named for tests.
  explicit CellStatusView(QWidget* parent = nullptr);

 public Q_SLOTS:
  /// The supervisor's state in words; green while it runs, red when not.
  void showSupervisor(const QString& state, bool running);
  /// Whether the correction planner is up.
  void showPlanner(bool running);
  /// The controller's state line as the RAPID bridge reports it.
  void showRobot(const QString& text);
  /// The laser output: "ON" on red, or "off".
  void showLaser(bool on);
  /// The bridge has said nothing for `seconds`: robot and laser unknown.
  void showRobotSilent(double seconds);

 private:
  QLabel* supervisor_ = nullptr;
  QLabel* planner_ = nullptr;
  QLabel* robot_ = nullptr;
  QLabel* laser_ = nullptr;
};

}  // namespace laam_correction
