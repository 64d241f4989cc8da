#include "cell_status_view.hpp"

#include <QFormLayout>
#include <QLabel>

namespace laam_correction {

CellStatusView::CellStatusView(QWidget* parent) : QGroupBox("Cell", parent) {
  auto* form = new QFormLayout(this);
  supervisor_ = new QLabel;
  planner_ = new QLabel;
  robot_ = new QLabel("no state from the RAPID bridge yet");
  robot_->setWordWrap(true);
  laser_ = new QLabel("unknown");
  form->addRow("Supervisor:", supervisor_);
  form->addRow("Planner:", planner_);
  form->addRow("Robot:", robot_);
  form->addRow("Laser:", laser_);
  supervisor_->setObjectName("supervisor");
  laser_->setObjectName("laser");
}

void CellStatusView::showSupervisor(const QString& state, bool running) {
  supervisor_->setText(state);
  supervisor_->setStyleSheet(running ? "color: #006000;" : "color: #c00000;");
}

void CellStatusView::showPlanner(bool running) {
  planner_->setText(running ? "running" : "not running");
  planner_->setStyleSheet(running ? "color: #006000;" : "color: gray;");
}

void CellStatusView::showRobot(const QString& text) { robot_->setText(text); }

void CellStatusView::showLaser(bool on) {
  laser_->setText(on ? "ON" : "off");
  laser_->setStyleSheet(on ? "color: white; background: #d00000; font-weight: bold;" : "color: #006000;");
}

void CellStatusView::showRobotSilent(double seconds) {
  robot_->setText(QString("no state from the RAPID bridge for %1 s").arg(seconds));
  laser_->setText("unknown");
  laser_->setStyleSheet("");
}

}  // namespace laam_correction
