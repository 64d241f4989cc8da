// RViz operator panel for the LAAM cell (issue 6, section 2).
//
// Drives the /laam/build action (BuildPart), the supervisor's std_srvs/Trigger services
// (/laam/supervisor/{pause,resume,scan_now,plan_now,execute_correction}) and the correction
// planner's dynamic_reconfigure server (/laam/correction_planner), and shows the build's
// feedback, /laam/plan/report and /laam/robot/state. See docs/operator_panel.md.
//
// Threading: every ROS callback runs on the panel's own callback queue, served by an
// AsyncSpinner; service calls and service look-ups run on detached worker threads. None of
// them touches a widget: they post closures to the GUI thread through a Mailbox, which the
// destructor closes so that late results are dropped instead of reaching a deleted panel.
#pragma once

#ifndef Q_MOC_RUN
#include <actionlib/client/simple_action_client.h>
#include <dynamic_reconfigure/Config.h>
#include <dynamic_reconfigure/ConfigDescription.h>
#include <actionlib_msgs/GoalStatusArray.h>
#include <laam_correction/BuildPartAction.h>
#include <laam_correction/DefectReport.h>
#include <laam_correction/RobotState.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rviz/panel.h>
#endif

#include <QString>

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

class QCheckBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTimer;
class QWidget;

namespace laam_correction {

// Closures from non-GUI threads to the GUI thread; close() makes later posts no-ops.
class Mailbox {
 public:
  explicit Mailbox(QObject* target) : target_(target) {}
  void post(std::function<void()> f);
  void close();
  bool open();

 private:
  std::mutex mutex_;
  QObject* target_;
};

class CellPanel : public rviz::Panel {
  Q_OBJECT
 public:
  // Interface names (DESIGN.md; docs/operator_panel.md).
  static constexpr const char* kBuildAction = "/laam/build";
  static constexpr const char* kSupervisorNs = "/laam/supervisor/";
  static constexpr const char* kPlannerNs = "/laam/correction_planner";
  static constexpr const char* kReportTopic = "/laam/plan/report";
  static constexpr const char* kRobotStateTopic = "/laam/robot/state";

  explicit CellPanel(QWidget* parent = nullptr);
  ~CellPanel() override;

  void onInitialize() override;
  void load(const rviz::Config& config) override;
  void save(rviz::Config config) const override;

 private Q_SLOTS:
  void onStart();
  void onPause();
  void onResume();
  void onCancel();
  void onScanNow();
  void onPlanNow();
  void onExecuteCorrection();
  void onApplyParameters();
  void onRevertParameters();
  void onBrowsePartFile();
  void onPoll();
  void onCheckDisplays();
  void onSettingEdited();
  void onParameterEdited();

 private:
  using Client = actionlib::SimpleActionClient<laam_correction::BuildPartAction>;
  enum class Severity { Info, Warn, Error };

  // One live-tunable planner parameter: SI on the wire, scaled for display.
  struct PlannerParam {
    std::string name;   // dynamic_reconfigure name
    QString label;
    QString unit;       // shown unit ("mm" or "")
    double scale;       // display value = SI value * scale
    int decimals;
    bool is_int;
    double default_si;  // paper / core default, used until the server reports its value
    QDoubleSpinBox* box = nullptr;
    bool on_server = false;
  };

  QWidget* buildUi();
  void setupRos();
  void log(Severity severity, const QString& text);
  void updateEnabled();
  void callTrigger(const std::string& service, const QString& what);
  void onTriggerDone(const std::string& service, const QString& what, bool reached, bool success,
                     const QString& message);
  void startServicePoller();
  void onRosThread(std::function<void()> f);  // runs f on the panel's ROS callback queue

  // GUI-thread handlers of posted ROS data.
  void handleActive(int generation);
  void handleFeedback(int generation, const laam_correction::BuildPartFeedback& fb);
  void showFeedback(const laam_correction::BuildPartFeedback& fb);
  // A build this panel did not start (laam_build, another panel): watched through the action's
  // status and feedback topics; pause, resume and cancel work on it too.
  void handleBuildStatus(const actionlib_msgs::GoalStatusArray& status);
  void handleDone(int generation, const actionlib::SimpleClientGoalState& state,
                  const laam_correction::BuildPartResult* result);
  void handleReport(const laam_correction::DefectReport& report);
  void handleRobotState(const laam_correction::RobotState& state);
  void handleDescription(const dynamic_reconfigure::ConfigDescription& description);
  void handleParameterUpdate(const dynamic_reconfigure::Config& config);
  void handleServices(const std::set<std::string>& present);
  void showStep(const std::string& step);

  // ROS (constructed after ros::init, which RViz has done before loading plugins).
  ros::NodeHandle nh_;
  ros::CallbackQueue queue_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  std::unique_ptr<Client> client_;
  ros::Subscriber report_sub_, robot_sub_, description_sub_, update_sub_, status_sub_, feedback_sub_;
  ros::Publisher cancel_pub_;
  std::shared_ptr<Mailbox> mailbox_;
  std::shared_ptr<std::atomic<bool>> poller_stop_;

  // State (GUI thread only).
  bool ros_ok_ = true;
  bool server_connected_ = false;
  bool server_known_ = false;  // connection state logged at least once
  bool goal_active_ = false;
  bool foreign_active_ = false;        // a build started elsewhere is running
  actionlib_msgs::GoalID foreign_goal_;
  std::set<std::string> own_goal_ids_;  // goals this panel sent (seen on the status topic)
  bool paused_ = false;
  bool plan_ready_ = false;    // last report asked for correction layers not executed yet
  int goal_generation_ = 0;
  double goal_layer_height_ = 0.0;
  bool planner_present_ = false;
  bool planner_known_ = false;
  bool parameters_dirty_ = false;
  std::set<std::string> services_;        // supervisor / planner services seen running
  std::set<std::string> pending_calls_;   // Trigger services with a call in flight
  std::string last_robot_event_;
  ros::WallTime last_robot_state_;
  bool robot_silent_logged_ = false;
  std::map<QString, int> display_levels_;  // display name -> last logged status level
  QString display_summary_;
  std::vector<PlannerParam> params_;

  // Widgets.
  QLabel* supervisor_label_ = nullptr;
  QLabel* planner_label_ = nullptr;
  QLabel* robot_label_ = nullptr;
  QLabel* laser_label_ = nullptr;
  QLineEdit* part_file_ = nullptr;
  QPushButton* browse_button_ = nullptr;
  QDoubleSpinBox* layer_height_ = nullptr;   // mm
  QDoubleSpinBox* cycle_height_ = nullptr;   // mm
  QLabel* cycle_layers_label_ = nullptr;
  QDoubleSpinBox* total_height_ = nullptr;   // mm
  QCheckBox* correction_ = nullptr;
  QSpinBox* seed_ = nullptr;
  QPushButton* start_button_ = nullptr;
  QPushButton* pause_button_ = nullptr;
  QPushButton* resume_button_ = nullptr;
  QPushButton* cancel_button_ = nullptr;
  QPushButton* scan_button_ = nullptr;
  QPushButton* plan_button_ = nullptr;
  QPushButton* execute_button_ = nullptr;
  std::vector<QLabel*> step_labels_;
  QLabel* cycle_label_ = nullptr;
  QLabel* layer_label_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QLabel* delta_h_label_ = nullptr;
  QLabel* height_label_ = nullptr;
  QLabel* volume_label_ = nullptr;
  QLabel* timing_label_ = nullptr;
  QLabel* params_note_ = nullptr;
  QPushButton* apply_button_ = nullptr;
  QPushButton* revert_button_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  QTimer* poll_timer_ = nullptr;
  QTimer* display_timer_ = nullptr;
};

}  // namespace laam_correction
