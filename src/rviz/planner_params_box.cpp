#include "planner_params_box.hpp"

#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>

namespace laam_correction {

PlannerParamsBox::PlannerParamsBox(std::vector<PlannerParamDef> defs, const QString& server, QWidget* parent)
    : QGroupBox("Correction planner parameters", parent), server_(server) {
  auto* pf = new QFormLayout(this);
  for (auto& d : defs) {
    Param p{std::move(d)};
    p.box = new QDoubleSpinBox;
    p.box->setDecimals(p.def.decimals);
    p.box->setRange(p.def.is_int ? 0 : -10000, 10000);  // until the planner reports its own limits
    if (!p.def.unit.isEmpty()) p.box->setSuffix(" " + p.def.unit);
    p.box->setValue(p.def.default_si * p.def.scale);
    p.box->setObjectName(QString::fromStdString("param_" + p.def.name));
    pf->addRow(p.def.label + ":", p.box);
    connect(p.box, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, &PlannerParamsBox::onValueEdited);
    params_.push_back(std::move(p));
  }
  note_ = new QLabel;
  note_->setWordWrap(true);
  pf->addRow(note_);
  auto* row = new QHBoxLayout;
  apply_ = new QPushButton("Apply");
  revert_ = new QPushButton("Revert to planner's");
  apply_->setObjectName("apply_parameters");
  row->addWidget(apply_);
  row->addWidget(revert_);
  pf->addRow(row);
  connect(apply_, &QPushButton::clicked, this, &PlannerParamsBox::applyRequested);
  connect(revert_, &QPushButton::clicked, this, &PlannerParamsBox::revertRequested);
  refresh();
}

QStringList PlannerParamsBox::declare(const std::set<std::string>& names,
                                      const std::map<std::string, std::pair<double, double>>& limits) {
  QStringList missing;
  for (auto& p : params_) {
    p.on_server = names.count(p.def.name) > 0;
    if (!p.on_server) {
      missing << QString::fromStdString(p.def.name);
      continue;
    }
    auto it = limits.find(p.def.name);
    if (it != limits.end() && it->second.second > it->second.first) {
      const QSignalBlocker block(p.box);
      const double v = p.box->value();
      p.box->setRange(it->second.first * p.def.scale, it->second.second * p.def.scale);
      p.box->setValue(v);
    }
  }
  refresh();
  return missing;
}

void PlannerParamsBox::showPlannerValues(const std::map<std::string, double>& si) {
  if (edited_) return;  // do not overwrite what the operator is editing
  for (auto& p : params_) {
    auto it = si.find(p.def.name);
    if (it == si.end()) continue;
    const QSignalBlocker block(p.box);
    p.box->setValue(it->second * p.def.scale);
  }
}

std::vector<PlannerParamValue> PlannerParamsBox::valuesToSend() const {
  std::vector<PlannerParamValue> out;
  for (const auto& p : params_)
    if (p.on_server)
      out.push_back({p.def.name, p.box->value() / p.def.scale, p.def.is_int, p.def.label + " " + p.box->text()});
  return out;
}

std::vector<std::pair<std::string, double>> PlannerParamsBox::values() const {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& p : params_) out.emplace_back(p.def.name, p.box->value() / p.def.scale);
  return out;
}

void PlannerParamsBox::restore(const std::map<std::string, double>& si) {
  bool any = false;
  for (auto& p : params_) {
    auto it = si.find(p.def.name);
    if (it == si.end()) continue;
    const QSignalBlocker block(p.box);
    p.box->setValue(it->second * p.def.scale);
    any = true;
  }
  // Saved values differ from what a running planner uses until Apply is pressed.
  setEdited(any);
}

std::vector<std::string> PlannerParamsBox::names() const {
  std::vector<std::string> out;
  for (const auto& p : params_) out.push_back(p.def.name);
  return out;
}

void PlannerParamsBox::setEdited(bool edited) {
  edited_ = edited;
  refresh();
}

void PlannerParamsBox::setPlannerState(bool planner_up, bool apply_pending) {
  planner_up_ = planner_up;
  apply_pending_ = apply_pending;
  refresh();
}

void PlannerParamsBox::onValueEdited() {
  setEdited(true);
  Q_EMIT edited();
}

void PlannerParamsBox::refresh() {
  for (auto& p : params_) {
    const QString name = QString::fromStdString(p.def.name);
    p.box->setEnabled(planner_up_ && p.on_server);
    p.box->setToolTip(p.on_server ? QString("dynamic_reconfigure '%1' on %2 (SI on the wire)").arg(name, server_)
                                  : QString("the planner reports no parameter '%1'").arg(name));
  }
  apply_->setEnabled(planner_up_ && edited_ && !apply_pending_);
  revert_->setEnabled(planner_up_ && edited_);
  note_->setText(planner_up_ ? (edited_ ? "edited: press Apply to send" : "as the planner runs")
                             : QString("planner not running (%1): values kept for later").arg(server_));
  note_->setStyleSheet(planner_up_ ? "" : "color: gray;");
}

}  // namespace laam_correction
