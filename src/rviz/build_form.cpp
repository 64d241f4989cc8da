#include "build_form.hpp"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>

#include <cmath>
#include <initializer_list>

namespace laam_correction {

namespace {

QDoubleSpinBox* mmBox(double lo, double hi, int decimals, double value, const char* tip) {
  auto* b = new QDoubleSpinBox;
  b->setRange(lo, hi);
  b->setDecimals(decimals);
  b->setSuffix(" mm");
  b->setValue(value);
  b->setToolTip(tip);
  return b;
}

}  // namespace

BuildForm::BuildForm(QWidget* parent) : QGroupBox("Build", parent) {
  auto* form = new QFormLayout(this);
  auto* file_row = new QHBoxLayout;
  part_file_ = new QLineEdit;
  part_file_->setPlaceholderText("empty: default 30x30x16 mm block");
  part_file_->setToolTip("STL file of the part, as the supervisor's machine sees it");
  browse_ = new QPushButton("…");
  browse_->setMaximumWidth(30);
  file_row->addWidget(part_file_);
  file_row->addWidget(browse_);
  form->addRow("Part (STL):", file_row);

  layer_height_ = mmBox(0.05, 5.0, 3, 0.5, "h, layer height (Table 1: 0.5 mm); sent in metres");
  layer_height_->setSingleStep(0.05);
  form->addRow("Layer height h:", layer_height_);

  auto* cycle_row = new QHBoxLayout;
  cycle_height_ = mmBox(0.05, 500.0, 2, 4.0, "H_n, height deposited between two scans (paper: 4 mm = 8 layers)");
  cycle_height_->setSingleStep(0.5);
  cycle_layers_ = new QLabel;
  cycle_row->addWidget(cycle_height_);
  cycle_row->addWidget(cycle_layers_);
  form->addRow("Cycle height H_n:", cycle_row);

  total_height_ = mmBox(0.0, 1000.0, 2, 0.0, "Height to build; 0 builds the part's full height");
  total_height_->setSpecialValueText("part's height");
  form->addRow("Total height:", total_height_);

  correction_ = new QCheckBox("on (off: open-loop baseline)");
  correction_->setChecked(true);
  form->addRow("Correction:", correction_);

  seed_ = new QSpinBox;
  seed_->setRange(0, 2147483647);
  seed_->setToolTip("Seed of the deposition twin (simulation only)");
  form->addRow("Twin seed:", seed_);

  auto* run_grid = new QGridLayout;
  start_ = new QPushButton("Start");
  pause_ = new QPushButton("Pause");
  resume_ = new QPushButton("Resume");
  cancel_ = new QPushButton("Cancel (laser off)");
  cancel_->setStyleSheet("QPushButton:enabled { color: #b00000; font-weight: bold; }");
  run_grid->addWidget(start_, 0, 0);
  run_grid->addWidget(cancel_, 0, 1);
  run_grid->addWidget(pause_, 1, 0);
  run_grid->addWidget(resume_, 1, 1);
  form->addRow(run_grid);

  // Object names: for style sheets and for tests that drive the panel (test_cell_panel).
  part_file_->setObjectName("part_file");
  layer_height_->setObjectName("layer_height");
  cycle_height_->setObjectName("cycle_height");
  total_height_->setObjectName("total_height");
  correction_->setObjectName("correction");
  seed_->setObjectName("seed");
  start_->setObjectName("start");
  pause_->setObjectName("pause");
  resume_->setObjectName("resume");
  cancel_->setObjectName("cancel");

  connect(start_, &QPushButton::clicked, this, &BuildForm::startRequested);
  connect(pause_, &QPushButton::clicked, this, &BuildForm::pauseRequested);
  connect(resume_, &QPushButton::clicked, this, &BuildForm::resumeRequested);
  connect(cancel_, &QPushButton::clicked, this, &BuildForm::cancelRequested);
  connect(browse_, &QPushButton::clicked, this, &BuildForm::onBrowse);
  connect(part_file_, &QLineEdit::textChanged, this, &BuildForm::onEdited);
  for (auto* box : {layer_height_, cycle_height_, total_height_})
    connect(box, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, &BuildForm::onEdited);
  connect(correction_, &QCheckBox::toggled, this, &BuildForm::onEdited);
  connect(seed_, QOverload<int>::of(&QSpinBox::valueChanged), this, &BuildForm::onEdited);
  onEdited();
}

BuildSettings BuildForm::settings() const {
  BuildSettings s;
  s.part_file = part_file_->text();
  s.layer_height = layer_height_->value() / 1000.0;  // mm on screen, metres out
  s.cycle_height = cycle_height_->value() / 1000.0;
  s.total_height = total_height_->value() / 1000.0;
  s.correction = correction_->isChecked();
  s.seed = seed_->value();
  return s;
}

void BuildForm::setSettings(const BuildSettings& s) {
  part_file_->setText(s.part_file);
  layer_height_->setValue(s.layer_height * 1000.0);
  cycle_height_->setValue(s.cycle_height * 1000.0);
  total_height_->setValue(s.total_height * 1000.0);
  correction_->setChecked(s.correction);
  seed_->setValue(s.seed);
}

void BuildForm::setControls(const RunControls& c) {
  start_->setEnabled(c.start);
  start_->setToolTip(c.supervisor_running ? "Send the build goal" : "The supervisor (action server) is not running");
  for (QWidget* w : std::initializer_list<QWidget*>{part_file_, browse_, layer_height_, cycle_height_, total_height_,
                                                    correction_, seed_})
    w->setEnabled(c.settings_editable);
  pause_->setEnabled(c.pause);
  resume_->setEnabled(c.resume);
  cancel_->setEnabled(c.cancel);
}

void BuildForm::onBrowse() {
  const QString f =
      QFileDialog::getOpenFileName(this, "Part to build", part_file_->text(), "STL files (*.stl *.STL);;All files (*)");
  if (!f.isEmpty()) part_file_->setText(f);
}

void BuildForm::onEdited() {
  const double h = layer_height_->value();
  const double layers = h > 0 ? cycle_height_->value() / h : 0;
  cycle_layers_->setText(
      QString("= %1 layers").arg(layers, 0, 'f', std::fabs(layers - std::round(layers)) < 1e-6 ? 0 : 1));
  Q_EMIT settingsEdited();
}

}  // namespace laam_correction
