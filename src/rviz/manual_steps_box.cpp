#include "manual_steps_box.hpp"

#include <QGridLayout>
#include <QMessageBox>
#include <QPushButton>

namespace laam_correction {

ManualStepsBox::ManualStepsBox(QWidget* parent) : QGroupBox("Manual steps (idle or paused)", parent) {
  auto* grid = new QGridLayout(this);
  scan_ = new QPushButton("Scan now");
  plan_ = new QPushButton("Plan correction");
  execute_ = new QPushButton("Execute correction");
  grid->addWidget(scan_, 0, 0);
  grid->addWidget(plan_, 0, 1);
  grid->addWidget(execute_, 1, 0, 1, 2);
  scan_->setObjectName("scan_now");
  plan_->setObjectName("plan_now");
  execute_->setObjectName("execute_correction");
  connect(scan_, &QPushButton::clicked, this, &ManualStepsBox::scanRequested);
  connect(plan_, &QPushButton::clicked, this, &ManualStepsBox::planRequested);
  connect(execute_, &QPushButton::clicked, this, &ManualStepsBox::onExecute);
}

void ManualStepsBox::setAvailable(bool scan, bool plan, bool execute, bool plan_ready) {
  scan_->setEnabled(scan);
  plan_->setEnabled(plan);
  execute_->setEnabled(execute);
  execute_->setToolTip(plan_ready ? "Run the planned correction layers (laser on)"
                                  : "No correction plan waiting to be executed");
}

void ManualStepsBox::onExecute() {
  // The laser goes on: make the operator confirm (a nested event loop; the GUI keeps running).
  if (QMessageBox::question(this, "Execute correction",
                            "Run the planned correction layers now? The laser will be switched on.") !=
      QMessageBox::Yes)
    return;
  Q_EMIT executeRequested();
}

}  // namespace laam_correction
