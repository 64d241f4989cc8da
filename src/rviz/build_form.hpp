// The panel's "Build" box: the BuildPart goal's settings and the run buttons (a plain QWidget,
// no ROS). Lengths are edited in millimetres and handed out in metres.
#pragma once

#include <QGroupBox>
#include <QString>

class QCheckBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QSpinBox;

namespace laam_correction {

/// What the operator set for the next build, SI (the goal's and the .rviz file's units).
struct BuildSettings {
  QString part_file;          ///< as typed (empty: the cell's default block)
  double layer_height = 0.0;  ///< m, h
  double cycle_height = 0.0;  ///< m, H_n
  double total_height = 0.0;  ///< m (0: the part's height)
  bool correction = true;     ///< false: open-loop baseline
  int seed = 0;               ///< deposition twin seed
};

/// Which run actions are possible now (the panel decides from the cell's state).
struct RunControls {
  bool start = false;               ///< Start enabled
  bool pause = false;               ///< Pause enabled
  bool resume = false;              ///< Resume enabled
  bool cancel = false;              ///< Cancel enabled
  bool settings_editable = true;    ///< false while this panel's goal runs
  bool supervisor_running = false;  ///< picks Start's tooltip
};

/// Build settings form with Start / Cancel / Pause / Resume.
class BuildForm : public QGroupBox {
  Q_OBJECT
 public:
  /// Builds the form with the paper's defaults (h 0.5 mm, H_n 4 mm, correction on).
  explicit BuildForm(QWidget* parent = nullptr);

  /// The settings as shown, in metres.
  BuildSettings settings() const;
  /// Shows `s` (metres), e.g. restored from the .rviz file.
  void setSettings(const BuildSettings& s);
  /// Enables the buttons and settings as `c` says.
  void setControls(const RunControls& c);

 Q_SIGNALS:
  /// Start pressed.
  void startRequested();
  /// Cancel pressed.
  void cancelRequested();
  /// Pause pressed.
  void pauseRequested();
  /// Resume pressed.
  void resumeRequested();
  /// Any setting changed (the panel marks its config dirty).
  void settingsEdited();

 private Q_SLOTS:
  void onBrowse();
  void onEdited();

 private:
  QLineEdit* part_file_ = nullptr;
  QPushButton* browse_ = nullptr;
  QDoubleSpinBox* layer_height_ = nullptr;  // mm
  QDoubleSpinBox* cycle_height_ = nullptr;  // mm
  QLabel* cycle_layers_ = nullptr;
  QDoubleSpinBox* total_height_ = nullptr;  // mm
  QCheckBox* correction_ = nullptr;
  QSpinBox* seed_ = nullptr;
  QPushButton* start_ = nullptr;
  QPushButton* pause_ = nullptr;
  QPushButton* resume_ = nullptr;
  QPushButton* cancel_ = nullptr;
};

}  // namespace laam_correction
