// The panel's "Correction planner parameters" box: the live-tunable planner parameters, SI
// in and out, scaled for display (a plain QWidget, no ROS; the panel talks to the planner).
#pragma once

#include <QGroupBox>
#include <QString>
#include <QStringList>

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

class QDoubleSpinBox;
class QLabel;
class QPushButton;

namespace laam_correction {

/// One tunable parameter: its dynamic_reconfigure name and how it is shown.
struct PlannerParamDef {
  std::string name;   ///< dynamic_reconfigure name (box object name "param_<name>")
  QString label;      ///< shown label
  QString unit;       ///< shown unit ("mm" or "")
  double scale;       ///< display value = SI value * scale
  int decimals;       ///< shown decimals
  bool is_int;        ///< an int parameter on the server
  double default_si;  ///< paper / core default, shown until the planner reports its value
};

/// A parameter's value to send to the planner.
struct PlannerParamValue {
  std::string name;  ///< dynamic_reconfigure name
  double si;         ///< value in SI units
  bool is_int;       ///< send as an int parameter
  QString shown;     ///< "label value unit", for the log
};

/// Parameter spin boxes with Apply / Revert and a note on the planner's state.
class PlannerParamsBox : public QGroupBox {
  Q_OBJECT
 public:
  /// Builds one box per definition; `server` names the planner in tooltips and the note.
  PlannerParamsBox(std::vector<PlannerParamDef> defs, const QString& server, QWidget* parent = nullptr);

  /// Marks the parameters the planner declares (`names`), takes its limits (SI, name -> [min, max])
  /// and returns the names of the ones it does not declare.
  QStringList declare(const std::set<std::string>& names,
                      const std::map<std::string, std::pair<double, double>>& limits);
  /// Shows the planner's current values (SI), unless the operator is editing.
  void showPlannerValues(const std::map<std::string, double>& si);
  /// The declared parameters' shown values, to send.
  std::vector<PlannerParamValue> valuesToSend() const;
  /// Every parameter's shown value (SI), in definition order, to save.
  std::vector<std::pair<std::string, double>> values() const;
  /// Shows saved values (SI); they count as edited until applied.
  void restore(const std::map<std::string, double>& si);
  /// The dynamic_reconfigure names, in definition order.
  std::vector<std::string> names() const;

  /// Whether the shown values were edited and not applied.
  bool isEdited() const { return edited_; }
  /// Sets the edited state (cleared once applied or reverted).
  void setEdited(bool edited);
  /// The planner is up (`planner_up`) and an apply is in flight (`apply_pending`): enables the boxes and buttons.
  void setPlannerState(bool planner_up, bool apply_pending);

 Q_SIGNALS:
  /// Apply pressed.
  void applyRequested();
  /// Revert pressed.
  void revertRequested();
  /// The operator changed a value.
  void edited();

 private Q_SLOTS:
  void onValueEdited();

 private:
  struct Param {
    PlannerParamDef def;
    QDoubleSpinBox* box = nullptr;
    bool on_server = false;
  };
  void refresh();

  std::vector<Param> params_;
  QString server_;
  bool edited_ = false;
  bool planner_up_ = false;
  bool apply_pending_ = false;
  QLabel* note_ = nullptr;
  QPushButton* apply_ = nullptr;
  QPushButton* revert_ = nullptr;
};

}  // namespace laam_correction
