// The panel's "Progress" box: the build cycle's five steps, cycle and layer counters, a
// progress bar, Δh against h, height against target, volume error and the last plan's timing
// (a plain QWidget, no ROS; SI in, millimetres on screen).
#pragma once

#include <QGroupBox>
#include <QString>

#include <vector>

class QLabel;
class QProgressBar;

namespace laam_correction {

/// One BuildPart feedback, SI (the message's fields without ROS).
struct BuildProgress {
  QString step;                ///< "deposit" | "scan" | "plan" | "correct" | "measure" | "update" | "done"
  int cycle = 0;               ///< i, 1-based
  int cycles = 0;              ///< N planned so far
  int layer = 0;               ///< j within the cycle, 1-based
  int layers = 0;              ///< n_i
  double delta_h = 0.0;        ///< m, last measured peak-to-valley (0: not measured yet)
  double height = 0.0;         ///< m, measured part height (0: not measured yet)
  double target_height = 0.0;  ///< m
  double volume_error = 0.0;   ///< m^3 so far
  double progress = 0.0;       ///< 0..1 of the whole build
};

/// How long the last plan took, per stage (a DefectReport's timing fields), seconds.
struct PlanTiming {
  int cycle = 0;                   ///< build cycle the plan was for
  unsigned points_inside = 0;      ///< scan points inside the cross-section
  unsigned correction_layers = 0;  ///< K
  double total = 0.0;              ///< s, whole plan
  double filter = 0.0;             ///< s
  double slice = 0.0;              ///< s
  double dbscan = 0.0;             ///< s
  double hull = 0.0;               ///< s
  double region = 0.0;             ///< s
  double toolpath = 0.0;           ///< s
};

/// Read-only view of where the build is.
class ProgressView : public QGroupBox {
  Q_OBJECT
 public:
  /// Builds the box; labels "cycle", "layer", "delta_h", "height", "volume_error", "timing" and
  /// the bar "progress" are named for tests.
  explicit ProgressView(QWidget* parent = nullptr);

 public Q_SLOTS:
  /// Shows one feedback; `layer_height` (m) is the goal's h, Δh's yardstick.
  void showProgress(const laam_correction::BuildProgress& p, double layer_height);
  /// Highlights the step `step` names; "done" greens all, anything else clears them.
  void showStep(const QString& step);
  /// The progress bar at `fraction` (clamped to 0..1) of the build.
  void setProgress(double fraction);
  /// Δh against h (m); red when the cycle corrects.
  void showDeltaH(double delta_h, double layer_height, bool correct);
  /// The last plan's timing (total; per stage in the tooltip).
  void showPlanTiming(const laam_correction::PlanTiming& t);

 private:
  std::vector<QLabel*> steps_;
  QProgressBar* bar_ = nullptr;
  QLabel* cycle_ = nullptr;
  QLabel* layer_ = nullptr;
  QLabel* delta_h_ = nullptr;
  QLabel* height_ = nullptr;
  QLabel* volume_ = nullptr;
  QLabel* timing_ = nullptr;
};

}  // namespace laam_correction
