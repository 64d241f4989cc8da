#include "cell_panel.hpp"

#include <dynamic_reconfigure/Reconfigure.h>
#include <pluginlib/class_list_macros.hpp>
#include <rviz/display.h>
#include <rviz/display_context.h>
#include <rviz/display_group.h>
#include <rviz/visualization_manager.h>
#include <rviz/properties/status_list.h>
#include <rviz/properties/status_property.h>
#include <std_srvs/Trigger.h>

#include <QCheckBox>
#include <QDateTime>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QMetaObject>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSpinBox>
#include <QTimer>
#include <QVBoxLayout>

#include <cmath>
#include <thread>

namespace laam_correction {

namespace {

// The five steps of a build cycle (paper Fig. 3) and the feedback step names that light them.
struct StepDef {
  const char* label;
  std::vector<std::string> names;
};
const std::vector<StepDef>& stepDefs() {
  static const std::vector<StepDef> defs = {
      {"1 deposit", {"deposit"}},
      {"2 scan", {"scan"}},
      {"3 plan", {"plan"}},
      {"4 correct", {"correct"}},
      {"5 update", {"measure", "update"}},
  };
  return defs;
}

const char* const kTriggerServices[] = {"pause", "resume", "scan_now", "plan_now",
                                        "execute_correction"};

QString mm(double metres, int decimals = 2) {
  return QString::number(metres * 1000.0, 'f', decimals) + " mm";
}

QString mm3(double cubic_metres) { return QString::number(cubic_metres * 1e9, 'f', 1) + " mm³"; }

QString stateWords(const actionlib::SimpleClientGoalState& state) {
  using S = actionlib::SimpleClientGoalState;
  switch (state.state_) {
    case S::PENDING: return "waiting for the supervisor";
    case S::ACTIVE: return "running";
    case S::RECALLED: return "cancelled before it started";
    case S::REJECTED: return "refused by the supervisor";
    case S::PREEMPTED: return "cancelled";
    case S::ABORTED: return "stopped by the supervisor (failure)";
    case S::SUCCEEDED: return "finished";
    case S::LOST: return "lost (the supervisor restarted or forgot the goal)";
  }
  return QString::fromStdString(state.toString());
}

// Runs a closure on a ros::CallbackQueue.
class FunctionCallback : public ros::CallbackInterface {
 public:
  explicit FunctionCallback(std::function<void()> f) : f_(std::move(f)) {}
  CallResult call() override {
    f_();
    return Success;
  }

 private:
  std::function<void()> f_;
};

}  // namespace

// ---------------------------------------------------------------------------
void Mailbox::post(std::function<void()> f) {
  std::lock_guard<std::mutex> lock(mutex_);
  // Holding the lock while posting: close() cannot complete (and the target be deleted)
  // between the check and the post. Queued events to a deleted QObject are discarded by Qt.
  if (target_) QMetaObject::invokeMethod(target_, std::move(f), Qt::QueuedConnection);
}

void Mailbox::close() {
  std::lock_guard<std::mutex> lock(mutex_);
  target_ = nullptr;
}

bool Mailbox::open() {
  std::lock_guard<std::mutex> lock(mutex_);
  return target_ != nullptr;
}

// ---------------------------------------------------------------------------
CellPanel::CellPanel(QWidget* parent) : rviz::Panel(parent) {
  // Defaults: the core library's (paper / authors') values, SI.
  params_ = {
      {"voxel_size", "voxel", "mm", 1000.0, 3, false, 0.0003},
      {"dbscan_eps", "DBSCAN eps", "mm", 1000.0, 3, false, 0.0008},
      {"dbscan_min_pts", "DBSCAN min_pts", "", 1.0, 0, true, 10},
      {"hull_delta", "hull δ", "mm", 1000.0, 2, false, 0.004},
      {"zigzag_dx", "zigzag Δx", "mm", 1000.0, 3, false, 0.001},
      {"zigzag_dy", "zigzag Δy", "mm", 1000.0, 1, false, 1.0},
      {"zigzag_nl", "zigzag nl", "", 1.0, 0, true, 150},
  };

  auto* scroll = new QScrollArea;
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);  // narrow dock: widgets shrink instead
  scroll->setWidget(buildUi());
  auto* outer = new QVBoxLayout;
  outer->setContentsMargins(0, 0, 0, 0);
  outer->addWidget(scroll);
  setLayout(outer);

  mailbox_ = std::make_shared<Mailbox>(this);
  setupRos();

  poll_timer_ = new QTimer(this);
  connect(poll_timer_, &QTimer::timeout, this, &CellPanel::onPoll);
  poll_timer_->start(250);
  display_timer_ = new QTimer(this);
  connect(display_timer_, &QTimer::timeout, this, &CellPanel::onCheckDisplays);

  updateEnabled();
  log(Severity::Info, "ready; waiting for the supervisor on " + QString(kBuildAction));
}

CellPanel::~CellPanel() {
  mailbox_->close();
  *poller_stop_ = true;
  // Stop the spinner and drop what is still queued before the client and subscribers it
  // serves go away; anything already posted to the GUI is discarded with this QObject.
  spinner_->stop();
  queue_.clear();
  report_sub_.shutdown();
  robot_sub_.shutdown();
  description_sub_.shutdown();
  update_sub_.shutdown();
  client_.reset();
}

void CellPanel::onRosThread(std::function<void()> f) {
  queue_.addCallback(boost::make_shared<FunctionCallback>(std::move(f)));
}

void CellPanel::onInitialize() {
  // The display context exists only inside RViz: watch the displays' status from then on.
  display_timer_->start(1000);
}

// ---------------------------------------------------------------------------
QWidget* CellPanel::buildUi() {
  auto* root = new QWidget;
  auto* v = new QVBoxLayout(root);

  // Connection / cell status.
  auto* status_box = new QGroupBox("Cell");
  auto* status_form = new QFormLayout(status_box);
  supervisor_label_ = new QLabel;
  planner_label_ = new QLabel;
  robot_label_ = new QLabel("no state from the RAPID bridge yet");
  robot_label_->setWordWrap(true);
  laser_label_ = new QLabel("unknown");
  status_form->addRow("Supervisor:", supervisor_label_);
  status_form->addRow("Planner:", planner_label_);
  status_form->addRow("Robot:", robot_label_);
  status_form->addRow("Laser:", laser_label_);
  v->addWidget(status_box);

  // Build goal.
  auto* build_box = new QGroupBox("Build");
  auto* form = new QFormLayout(build_box);
  auto* file_row = new QHBoxLayout;
  part_file_ = new QLineEdit;
  part_file_->setPlaceholderText("empty: default 30x30x16 mm block");
  part_file_->setToolTip("STL file of the part, as the supervisor's machine sees it");
  browse_button_ = new QPushButton("…");
  browse_button_->setMaximumWidth(30);
  file_row->addWidget(part_file_);
  file_row->addWidget(browse_button_);
  form->addRow("Part (STL):", file_row);

  layer_height_ = new QDoubleSpinBox;
  layer_height_->setRange(0.05, 5.0);
  layer_height_->setDecimals(3);
  layer_height_->setSingleStep(0.05);
  layer_height_->setSuffix(" mm");
  layer_height_->setValue(0.5);
  layer_height_->setToolTip("h, layer height (Table 1: 0.5 mm); sent in metres");
  form->addRow("Layer height h:", layer_height_);

  auto* cycle_row = new QHBoxLayout;
  cycle_height_ = new QDoubleSpinBox;
  cycle_height_->setRange(0.05, 500.0);
  cycle_height_->setDecimals(2);
  cycle_height_->setSingleStep(0.5);
  cycle_height_->setSuffix(" mm");
  cycle_height_->setValue(4.0);
  cycle_height_->setToolTip("H_n, height deposited between two scans (paper: 4 mm = 8 layers)");
  cycle_layers_label_ = new QLabel;
  cycle_row->addWidget(cycle_height_);
  cycle_row->addWidget(cycle_layers_label_);
  form->addRow("Cycle height H_n:", cycle_row);

  total_height_ = new QDoubleSpinBox;
  total_height_->setRange(0.0, 1000.0);
  total_height_->setDecimals(2);
  total_height_->setSuffix(" mm");
  total_height_->setSpecialValueText("part's height");
  total_height_->setValue(0.0);
  total_height_->setToolTip("Height to build; 0 builds the part's full height");
  form->addRow("Total height:", total_height_);

  correction_ = new QCheckBox("on (off: open-loop baseline)");
  correction_->setChecked(true);
  form->addRow("Correction:", correction_);

  seed_ = new QSpinBox;
  seed_->setRange(0, 2147483647);
  seed_->setToolTip("Seed of the deposition twin (simulation only)");
  form->addRow("Twin seed:", seed_);

  auto* run_grid = new QGridLayout;
  start_button_ = new QPushButton("Start");
  pause_button_ = new QPushButton("Pause");
  resume_button_ = new QPushButton("Resume");
  cancel_button_ = new QPushButton("Cancel (laser off)");
  cancel_button_->setStyleSheet("QPushButton:enabled { color: #b00000; font-weight: bold; }");
  run_grid->addWidget(start_button_, 0, 0);
  run_grid->addWidget(cancel_button_, 0, 1);
  run_grid->addWidget(pause_button_, 1, 0);
  run_grid->addWidget(resume_button_, 1, 1);
  form->addRow(run_grid);
  v->addWidget(build_box);

  // Manual steps.
  auto* manual_box = new QGroupBox("Manual steps (idle or paused)");
  auto* manual_grid = new QGridLayout(manual_box);
  scan_button_ = new QPushButton("Scan now");
  plan_button_ = new QPushButton("Plan correction");
  execute_button_ = new QPushButton("Execute correction");
  manual_grid->addWidget(scan_button_, 0, 0);
  manual_grid->addWidget(plan_button_, 0, 1);
  manual_grid->addWidget(execute_button_, 1, 0, 1, 2);
  v->addWidget(manual_box);

  // Progress.
  auto* progress_box = new QGroupBox("Progress");
  auto* pv = new QVBoxLayout(progress_box);
  auto* steps_row = new QHBoxLayout;
  for (const auto& def : stepDefs()) {
    auto* l = new QLabel(def.label);
    l->setAlignment(Qt::AlignCenter);
    l->setFrameShape(QFrame::StyledPanel);
    step_labels_.push_back(l);
    steps_row->addWidget(l);
  }
  pv->addLayout(steps_row);
  progress_ = new QProgressBar;
  progress_->setRange(0, 1000);
  progress_->setValue(0);
  progress_->setFormat("%p% of the build");
  pv->addWidget(progress_);
  auto* grid = new QFormLayout;
  cycle_label_ = new QLabel("–");
  layer_label_ = new QLabel("–");
  delta_h_label_ = new QLabel("–");
  height_label_ = new QLabel("–");
  volume_label_ = new QLabel("–");
  timing_label_ = new QLabel("–");
  grid->addRow("Cycle i / N:", cycle_label_);
  grid->addRow("Layer j / n_i:", layer_label_);
  grid->addRow("Δh vs h:", delta_h_label_);
  grid->addRow("Height / target:", height_label_);
  grid->addRow("Volume error:", volume_label_);
  grid->addRow("Last plan:", timing_label_);
  pv->addLayout(grid);
  v->addWidget(progress_box);

  // Planner parameters.
  auto* params_box = new QGroupBox("Correction planner parameters");
  auto* pf = new QFormLayout(params_box);
  for (auto& p : params_) {
    p.box = new QDoubleSpinBox;
    p.box->setDecimals(p.decimals);
    p.box->setRange(p.is_int ? 0 : -10000, 10000);  // until the planner reports its own limits
    if (!p.unit.isEmpty()) p.box->setSuffix(" " + p.unit);
    p.box->setValue(p.default_si * p.scale);
    pf->addRow(p.label + ":", p.box);
    connect(p.box, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
            &CellPanel::onParameterEdited);
  }
  params_note_ = new QLabel;
  params_note_->setWordWrap(true);
  pf->addRow(params_note_);
  auto* param_row = new QHBoxLayout;
  apply_button_ = new QPushButton("Apply");
  revert_button_ = new QPushButton("Revert to planner's");
  param_row->addWidget(apply_button_);
  param_row->addWidget(revert_button_);
  pf->addRow(param_row);
  v->addWidget(params_box);

  // Log.
  auto* log_box = new QGroupBox("Log");
  auto* lv = new QVBoxLayout(log_box);
  log_ = new QPlainTextEdit;
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(1000);
  log_->setMinimumHeight(120);
  lv->addWidget(log_);
  v->addWidget(log_box, 1);

  // Object names: for style sheets and for tests that drive the panel (test_cell_panel).
  const std::vector<std::pair<QObject*, const char*>> names = {
      {supervisor_label_, "supervisor"}, {part_file_, "part_file"}, {layer_height_, "layer_height"},
      {cycle_height_, "cycle_height"}, {total_height_, "total_height"}, {correction_, "correction"},
      {seed_, "seed"}, {start_button_, "start"}, {pause_button_, "pause"}, {resume_button_, "resume"},
      {cancel_button_, "cancel"}, {scan_button_, "scan_now"}, {plan_button_, "plan_now"},
      {execute_button_, "execute_correction"}, {progress_, "progress"}, {cycle_label_, "cycle"},
      {layer_label_, "layer"}, {delta_h_label_, "delta_h"}, {height_label_, "height"},
      {volume_label_, "volume_error"}, {timing_label_, "timing"}, {laser_label_, "laser"},
      {apply_button_, "apply_parameters"}, {log_, "log"}};
  for (const auto& n : names) n.first->setObjectName(n.second);
  for (auto& p : params_) p.box->setObjectName(QString::fromStdString("param_" + p.name));

  connect(start_button_, &QPushButton::clicked, this, &CellPanel::onStart);
  connect(pause_button_, &QPushButton::clicked, this, &CellPanel::onPause);
  connect(resume_button_, &QPushButton::clicked, this, &CellPanel::onResume);
  connect(cancel_button_, &QPushButton::clicked, this, &CellPanel::onCancel);
  connect(scan_button_, &QPushButton::clicked, this, &CellPanel::onScanNow);
  connect(plan_button_, &QPushButton::clicked, this, &CellPanel::onPlanNow);
  connect(execute_button_, &QPushButton::clicked, this, &CellPanel::onExecuteCorrection);
  connect(apply_button_, &QPushButton::clicked, this, &CellPanel::onApplyParameters);
  connect(revert_button_, &QPushButton::clicked, this, &CellPanel::onRevertParameters);
  connect(browse_button_, &QPushButton::clicked, this, &CellPanel::onBrowsePartFile);
  connect(part_file_, &QLineEdit::textChanged, this, &CellPanel::onSettingEdited);
  for (auto* box : {layer_height_, cycle_height_, total_height_})
    connect(box, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
            &CellPanel::onSettingEdited);
  connect(correction_, &QCheckBox::toggled, this, &CellPanel::onSettingEdited);
  connect(seed_, QOverload<int>::of(&QSpinBox::valueChanged), this, &CellPanel::onSettingEdited);
  onSettingEdited();
  return root;
}

void CellPanel::setupRos() {
  nh_.setCallbackQueue(&queue_);
  std::weak_ptr<Mailbox> weak = mailbox_;
  auto post = [weak](std::function<void()> f) {
    if (auto m = weak.lock()) m->post(std::move(f));
  };

  client_ = std::make_unique<Client>(nh_, kBuildAction, false);
  report_sub_ = nh_.subscribe<laam_correction::DefectReport>(
      kReportTopic, 5, [this, post](const laam_correction::DefectReport::ConstPtr& msg) {
        post([this, msg] { handleReport(*msg); });
      });
  robot_sub_ = nh_.subscribe<laam_correction::RobotState>(
      kRobotStateTopic, 5, [this, post](const laam_correction::RobotState::ConstPtr& msg) {
        post([this, msg] { handleRobotState(*msg); });
      });
  description_sub_ = nh_.subscribe<dynamic_reconfigure::ConfigDescription>(
      std::string(kPlannerNs) + "/parameter_descriptions", 1,
      [this, post](const dynamic_reconfigure::ConfigDescription::ConstPtr& msg) {
        post([this, msg] { handleDescription(*msg); });
      });
  update_sub_ = nh_.subscribe<dynamic_reconfigure::Config>(
      std::string(kPlannerNs) + "/parameter_updates", 1,
      [this, post](const dynamic_reconfigure::Config::ConstPtr& msg) {
        post([this, msg] { handleParameterUpdate(*msg); });
      });
  status_sub_ = nh_.subscribe<actionlib_msgs::GoalStatusArray>(
      std::string(kBuildAction) + "/status", 5, [this, post](const actionlib_msgs::GoalStatusArray::ConstPtr& msg) {
        post([this, msg] { handleBuildStatus(*msg); });
      });
  feedback_sub_ = nh_.subscribe<laam_correction::BuildPartActionFeedback>(
      std::string(kBuildAction) + "/feedback", 20,
      [this, post](const laam_correction::BuildPartActionFeedback::ConstPtr& msg) {
        post([this, msg] {
          if (foreign_active_ && !goal_active_ && msg->status.goal_id.id == foreign_goal_.id) showFeedback(msg->feedback);
        });
      });
  cancel_pub_ = nh_.advertise<actionlib_msgs::GoalID>(std::string(kBuildAction) + "/cancel", 1);
  spinner_ = std::make_unique<ros::AsyncSpinner>(1, &queue_);
  spinner_->start();
  startServicePoller();
}

// Looks the supervisor's and planner's services up once a second on a detached thread:
// a master look-up can take long (or hang while the master is down) and must not stall
// the GUI or the panel's destruction.
void CellPanel::startServicePoller() {
  poller_stop_ = std::make_shared<std::atomic<bool>>(false);
  std::vector<std::string> names;
  for (const char* s : kTriggerServices) names.push_back(std::string(kSupervisorNs) + s);
  names.push_back(std::string(kPlannerNs) + "/set_parameters");
  std::weak_ptr<Mailbox> weak = mailbox_;
  auto stop = poller_stop_;
  std::thread([this, names, weak, stop] {
    while (!*stop && ros::ok()) {
      std::set<std::string> present;
      for (const auto& n : names)
        if (ros::service::exists(n, false)) present.insert(n);
      if (*stop) break;
      auto m = weak.lock();
      if (!m) break;
      m->post([this, present] { handleServices(present); });
      m.reset();
      for (int i = 0; i < 10 && !*stop; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }).detach();
}

// ---------------------------------------------------------------------------
void CellPanel::log(Severity severity, const QString& text) {
  const QString stamp = QDateTime::currentDateTime().toString("HH:mm:ss");
  QString colour = "black";
  if (severity == Severity::Warn) colour = "#a06000";
  if (severity == Severity::Error) colour = "#c00000";
  log_->appendHtml(QString("<span style=\"color:%1\">%2 %3</span>")
                       .arg(colour, stamp, text.toHtmlEscaped()));
  // Also to rosout, so the console and the headless test see what the operator sees.
  const std::string s = "CellPanel: " + text.toStdString();
  switch (severity) {
    case Severity::Info: ROS_INFO_STREAM_NAMED("laam_cell_panel", s); break;
    case Severity::Warn: ROS_WARN_STREAM_NAMED("laam_cell_panel", s); break;
    case Severity::Error: ROS_ERROR_STREAM_NAMED("laam_cell_panel", s); break;
  }
}

void CellPanel::updateEnabled() {
  const auto has = [this](const char* s) {
    return services_.count(std::string(kSupervisorNs) + s) > 0 &&
           pending_calls_.count(std::string(kSupervisorNs) + s) == 0;
  };
  const bool active = goal_active_ || foreign_active_;
  const bool idle_or_paused = !active || paused_;
  start_button_->setEnabled(ros_ok_ && server_connected_ && !active);
  start_button_->setToolTip(server_connected_ ? "Send the build goal"
                                              : "The supervisor (action server) is not running");
  for (QWidget* w : std::initializer_list<QWidget*>{part_file_, browse_button_, layer_height_,
                                                    cycle_height_, total_height_, correction_, seed_})
    w->setEnabled(!goal_active_);
  pause_button_->setEnabled(ros_ok_ && active && !paused_ && has("pause"));
  resume_button_->setEnabled(ros_ok_ && active && paused_ && has("resume"));
  cancel_button_->setEnabled(active);
  scan_button_->setEnabled(ros_ok_ && idle_or_paused && has("scan_now"));
  plan_button_->setEnabled(ros_ok_ && idle_or_paused && has("plan_now"));
  execute_button_->setEnabled(ros_ok_ && idle_or_paused && plan_ready_ && has("execute_correction"));
  execute_button_->setToolTip(plan_ready_ ? "Run the planned correction layers (laser on)"
                                          : "No correction plan waiting to be executed");

  const bool planner_up = ros_ok_ && planner_present_ &&
                          services_.count(std::string(kPlannerNs) + "/set_parameters") > 0;
  for (auto& p : params_) {
    p.box->setEnabled(planner_up && p.on_server);
    p.box->setToolTip(p.on_server ? QString("dynamic_reconfigure '%1' on %2 (SI on the wire)")
                                        .arg(QString::fromStdString(p.name), kPlannerNs)
                                  : QString("the planner reports no parameter '%1'")
                                        .arg(QString::fromStdString(p.name)));
  }
  apply_button_->setEnabled(planner_up && parameters_dirty_ &&
                            pending_calls_.count(std::string(kPlannerNs) + "/set_parameters") == 0);
  revert_button_->setEnabled(planner_up && parameters_dirty_);
  params_note_->setText(planner_up ? (parameters_dirty_ ? "edited: press Apply to send" : "as the planner runs")
                                   : QString("planner not running (%1): values kept for later").arg(kPlannerNs));
  params_note_->setStyleSheet(planner_up ? "" : "color: gray;");
}

// ---------------------------------------------------------------------------
void CellPanel::onStart() {
  if (!server_connected_) {
    log(Severity::Error, "cannot start: the supervisor is not running");
    return;
  }
  laam_correction::BuildPartGoal goal;
  goal.part_file = part_file_->text().trimmed().toStdString();
  goal.layer_height = layer_height_->value() / 1000.0;  // mm on screen, metres on the wire
  goal.cycle_height = cycle_height_->value() / 1000.0;
  goal.total_height = total_height_->value() / 1000.0;
  goal.correction = correction_->isChecked();
  goal.seed = static_cast<uint32_t>(seed_->value());

  const int generation = ++goal_generation_;
  std::weak_ptr<Mailbox> weak = mailbox_;
  auto post = [weak](std::function<void()> f) {
    if (auto m = weak.lock()) m->post(std::move(f));
  };
  // Goal commands run on the panel's (single-threaded) ROS queue, like the client's own
  // callbacks: sending from the GUI thread races the goal's first status transition, which
  // actionlib then drops ("callback on a goalHandle that we're not tracking").
  onRosThread([this, goal, post, generation] {
  client_->sendGoal(
      goal,
      [this, post, generation](const actionlib::SimpleClientGoalState& state,
                               const laam_correction::BuildPartResultConstPtr& result) {
        post([this, generation, state, result] { handleDone(generation, state, result.get()); });
      },
      [this, post, generation] { post([this, generation] { handleActive(generation); }); },
      [this, post, generation](const laam_correction::BuildPartFeedbackConstPtr& fb) {
        post([this, generation, fb] { handleFeedback(generation, *fb); });
      });
  });
  goal_active_ = true;
  paused_ = false;
  goal_layer_height_ = goal.layer_height;
  progress_->setValue(0);
  showStep("");
  log(Severity::Info,
      QString("build sent: %1, h %2, H_n %3, total %4, correction %5, seed %6")
          .arg(goal.part_file.empty() ? QString("default block") : QString::fromStdString(goal.part_file),
               mm(goal.layer_height, 3), mm(goal.cycle_height),
               goal.total_height > 0 ? mm(goal.total_height) : QString("part's height"),
               goal.correction ? "on" : "off")
          .arg(goal.seed));
  updateEnabled();
}

void CellPanel::onPause() { callTrigger("pause", "pause"); }
void CellPanel::onResume() { callTrigger("resume", "resume"); }
void CellPanel::onScanNow() { callTrigger("scan_now", "scan now"); }
void CellPanel::onPlanNow() { callTrigger("plan_now", "plan correction"); }

void CellPanel::onExecuteCorrection() {
  // The laser goes on: make the operator confirm (a nested event loop; the GUI keeps running).
  if (QMessageBox::question(this, "Execute correction",
                            "Run the planned correction layers now? The laser will be switched on.") !=
      QMessageBox::Yes)
    return;
  callTrigger("execute_correction", "execute correction");
}

void CellPanel::onCancel() {
  if (!goal_active_ && foreign_active_) {
    const actionlib_msgs::GoalID id = foreign_goal_;
    onRosThread([this, id] { cancel_pub_.publish(id); });
    log(Severity::Warn, "cancel requested for the build started elsewhere: the supervisor stops the robot with the laser off");
    return;
  }
  if (!goal_active_) return;
  if (server_connected_) {
    onRosThread([this] { client_->cancelGoal(); });
    log(Severity::Warn, "cancel requested: the supervisor stops the robot with the laser off");
  } else {
    // Nobody to hear the cancel: stop tracking so a new build can be started when it returns.
    onRosThread([this] {
      client_->cancelGoal();
      client_->stopTrackingGoal();
    });
    ++goal_generation_;
    goal_active_ = false;
    paused_ = false;
    log(Severity::Error,
        "cancel sent, but the supervisor is not running: check at the controller that the laser is off");
  }
  updateEnabled();
}

void CellPanel::callTrigger(const std::string& service, const QString& what) {
  const std::string name = std::string(kSupervisorNs) + service;
  if (pending_calls_.count(name)) return;
  pending_calls_.insert(name);
  updateEnabled();
  log(Severity::Info, what + ": asking the supervisor (" + QString::fromStdString(name) + ")");
  std::weak_ptr<Mailbox> weak = mailbox_;
  // Detached: a supervisor that never answers must not hang the GUI nor RViz's exit.
  std::thread([this, name, what, weak] {
    std_srvs::Trigger srv;
    bool reached = ros::service::exists(name, false);
    bool ok = reached && ros::service::call(name, srv);
    const bool success = ok && srv.response.success;
    const QString message = QString::fromStdString(srv.response.message);
    if (auto m = weak.lock())
      m->post([this, name, what, reached, ok, success, message] {
        onTriggerDone(name, what, reached && ok, success, message);
      });
  }).detach();
}

void CellPanel::onTriggerDone(const std::string& service, const QString& what, bool reached,
                              bool success, const QString& message) {
  pending_calls_.erase(service);
  if (!reached) {
    log(Severity::Error, what + " failed: the supervisor did not answer on " +
                             QString::fromStdString(service));
  } else if (!success) {
    log(Severity::Error, what + " refused: " + (message.isEmpty() ? QString("no reason given") : message));
  } else {
    log(Severity::Info, what + " done" + (message.isEmpty() ? QString() : ": " + message));
    if (service == std::string(kSupervisorNs) + "pause") paused_ = true;
    if (service == std::string(kSupervisorNs) + "resume") paused_ = false;
    if (service == std::string(kSupervisorNs) + "execute_correction") plan_ready_ = false;
  }
  updateEnabled();
}

// ---------------------------------------------------------------------------
void CellPanel::handleActive(int generation) {
  if (generation != goal_generation_) return;
  log(Severity::Info, "the supervisor accepted the build and is running it");
}

void CellPanel::handleFeedback(int generation, const laam_correction::BuildPartFeedback& fb) {
  if (generation != goal_generation_) return;
  showFeedback(fb);
}

void CellPanel::handleBuildStatus(const actionlib_msgs::GoalStatusArray& status) {
  using actionlib_msgs::GoalStatus;
  const GoalStatus* running = nullptr;
  for (const auto& g : status.status_list) {
    const bool live = g.status == GoalStatus::PENDING || g.status == GoalStatus::ACTIVE ||
                      g.status == GoalStatus::PREEMPTING;
    if (!live) continue;
    // This panel's own build is followed through its client; remember its id so that a late
    // status message about it is not taken for someone else's build.
    if (goal_active_) own_goal_ids_.insert(g.goal_id.id);
    else if (!own_goal_ids_.count(g.goal_id.id)) running = &g;
  }
  if (goal_active_) return;
  if (running && (!foreign_active_ || running->goal_id.id != foreign_goal_.id)) {
    foreign_active_ = true;
    foreign_goal_ = running->goal_id;
    paused_ = false;
    progress_->setValue(0);
    log(Severity::Info, "a build started elsewhere (laam_build or another panel) is running: following it");
  } else if (!running && foreign_active_) {
    foreign_active_ = false;
    paused_ = false;
    showStep("");
    log(Severity::Info, "the build started elsewhere has ended (its outcome is in its build folder)");
  }
  updateEnabled();
}

void CellPanel::showFeedback(const laam_correction::BuildPartFeedback& fb) {
  showStep(fb.step);
  cycle_label_->setText(QString("%1 / %2").arg(fb.cycle).arg(fb.cycles));
  layer_label_->setText(QString("%1 / %2").arg(fb.layer).arg(fb.layers));
  progress_->setValue(static_cast<int>(std::lround(std::min(1.0, std::max(0.0, fb.progress)) * 1000.0)));
  const double h = goal_layer_height_;
  if (fb.delta_h > 0.0) {
    const bool over = fb.delta_h > h;
    delta_h_label_->setText(QString("%1 vs h %2 → %3")
                                .arg(mm(fb.delta_h, 3), mm(h, 3), over ? "correct" : "within h"));
    delta_h_label_->setStyleSheet(over ? "color: #c00000;" : "color: #006000;");
  } else {  // no scan planned in this build yet: nothing to compare
    delta_h_label_->setText(QString("– (not measured yet; h %1)").arg(mm(h, 3)));
    delta_h_label_->setStyleSheet("");
  }
  if (fb.height > 0.0)
    height_label_->setText(QString("%1 / %2 (%3 to go)")
                               .arg(mm(fb.height), mm(fb.target_height), mm(fb.target_height - fb.height)));
  else
    height_label_->setText(QString("– / %1 (not measured yet)").arg(mm(fb.target_height)));
  volume_label_->setText(mm3(fb.volume_error));
}

void CellPanel::handleDone(int generation, const actionlib::SimpleClientGoalState& state,
                           const laam_correction::BuildPartResult* result) {
  if (generation != goal_generation_) return;
  goal_active_ = false;
  paused_ = false;
  using S = actionlib::SimpleClientGoalState;
  Severity sev = state == S::SUCCEEDED ? Severity::Info
                 : (state == S::PREEMPTED || state == S::RECALLED) ? Severity::Warn
                                                                  : Severity::Error;
  QString text = "build " + stateWords(state);
  if (result) {
    if (!result->message.empty()) text += ": " + QString::fromStdString(result->message);
    if (state == S::SUCCEEDED)
      text += QString(" — final height %1, height error %2, volume error %3, %4 correction layers, files in %5")
                  .arg(mm(result->final_height), mm(result->height_error, 3), mm3(result->volume_error))
                  .arg(result->correction_layers)
                  .arg(QString::fromStdString(result->output_dir));
  }
  if (state == S::SUCCEEDED) {
    progress_->setValue(1000);
    showStep("done");
  }
  log(sev, text);
  updateEnabled();
}

void CellPanel::handleReport(const laam_correction::DefectReport& r) {
  timing_label_->setText(
      QString("%1 s (cycle %2, %3 points, K = %4)")
          .arg(r.time_total, 0, 'f', 2)
          .arg(r.cycle)
          .arg(r.points_inside)
          .arg(r.correction_layers));
  timing_label_->setToolTip(QString("filter %1 s, slice %2 s, DBSCAN %3 s, hull %4 s, region %5 s, "
                                    "tool path %6 s")
                                .arg(r.time_filter, 0, 'f', 3)
                                .arg(r.time_slice, 0, 'f', 3)
                                .arg(r.time_dbscan, 0, 'f', 3)
                                .arg(r.time_hull, 0, 'f', 3)
                                .arg(r.time_region, 0, 'f', 3)
                                .arg(r.time_toolpath, 0, 'f', 3));
  if (!goal_active_) {
    // Manual plan: no feedback comes, show the report's Δh.
    delta_h_label_->setText(QString("%1 vs h %2 → %3")
                                .arg(mm(r.delta_h, 3), mm(r.layer_height, 3), r.correct ? "correct" : "within h"));
    delta_h_label_->setStyleSheet(r.correct ? "color: #c00000;" : "color: #006000;");
  }
  plan_ready_ = r.correct && r.correction_layers > 0;
  log(Severity::Info, QString("plan for cycle %1: Δh %2 (h %3), %4, planned in %5 s")
                          .arg(r.cycle)
                          .arg(mm(r.delta_h, 3), mm(r.layer_height, 3),
                               r.correct ? QString("%1 correction layer(s)").arg(r.correction_layers)
                                         : QString("no correction needed"))
                          .arg(r.time_total, 0, 'f', 2));
  for (const auto& w : r.warnings) log(Severity::Warn, "planner: " + QString::fromStdString(w));
  updateEnabled();
}

void CellPanel::handleRobotState(const laam_correction::RobotState& s) {
  last_robot_state_ = ros::WallTime::now();
  if (robot_silent_logged_) log(Severity::Info, "the RAPID bridge reports again");
  robot_silent_logged_ = false;
  robot_label_->setText(QString("%1, %2, %3%4%5")
                            .arg(QString::fromStdString(s.controller_state),
                                 QString::fromStdString(s.operation_mode),
                                 QString::fromStdString(s.execution_state),
                                 s.program.empty() ? QString() : ", " + QString::fromStdString(s.program),
                                 (s.rws_ok && s.egm_ok) ? QString() : QString(" (link %1%2)")
                                     .arg(s.rws_ok ? "" : "RWS down ", s.egm_ok ? "" : "EGM down")));
  laser_label_->setText(s.laser_on ? "ON" : "off");
  laser_label_->setStyleSheet(s.laser_on ? "color: white; background: #d00000; font-weight: bold;"
                                         : "color: #006000;");
  if (!s.last_event.empty() && s.last_event != last_robot_event_) {
    const QString e = QString::fromStdString(s.last_event);
    const bool bad = e.contains("fault", Qt::CaseInsensitive) || e.contains("error", Qt::CaseInsensitive) ||
                     e.contains("stop", Qt::CaseInsensitive);
    log(bad ? Severity::Warn : Severity::Info, "robot: " + e);
  }
  last_robot_event_ = s.last_event;
}

void CellPanel::handleDescription(const dynamic_reconfigure::ConfigDescription& d) {
  std::map<std::string, std::pair<double, double>> range;
  for (const auto& p : d.max.doubles) range[p.name].second = p.value;
  for (const auto& p : d.min.doubles) range[p.name].first = p.value;
  for (const auto& p : d.max.ints) range[p.name].second = p.value;
  for (const auto& p : d.min.ints) range[p.name].first = p.value;
  std::set<std::string> names;
  for (const auto& g : d.groups)
    for (const auto& p : g.parameters) names.insert(p.name);
  QStringList missing;
  for (auto& p : params_) {
    p.on_server = names.count(p.name) > 0;
    if (!p.on_server) {
      missing << QString::fromStdString(p.name);
      continue;
    }
    auto it = range.find(p.name);
    if (it != range.end() && it->second.second > it->second.first) {
      const QSignalBlocker block(p.box);
      const double v = p.box->value();
      p.box->setRange(it->second.first * p.scale, it->second.second * p.scale);
      p.box->setValue(v);
    }
  }
  if (!missing.isEmpty())
    log(Severity::Warn, "the planner has no parameter(s) " + missing.join(", ") + ": shown greyed");
  updateEnabled();
}

void CellPanel::handleParameterUpdate(const dynamic_reconfigure::Config& c) {
  if (parameters_dirty_) return;  // do not overwrite what the operator is editing
  for (auto& p : params_) {
    const QSignalBlocker block(p.box);
    for (const auto& d : c.doubles)
      if (d.name == p.name) p.box->setValue(d.value * p.scale);
    for (const auto& i : c.ints)
      if (i.name == p.name) p.box->setValue(i.value * p.scale);
  }
}

void CellPanel::handleServices(const std::set<std::string>& present) {
  if (present == services_) return;
  for (const char* s : kTriggerServices) {
    const std::string n = std::string(kSupervisorNs) + s;
    if (services_.count(n) && !present.count(n))
      log(Severity::Warn, "the supervisor service " + QString::fromStdString(n) + " went away");
  }
  services_ = present;
  updateEnabled();
}

void CellPanel::showStep(const std::string& step) {
  const auto& defs = stepDefs();
  for (std::size_t i = 0; i < defs.size(); ++i) {
    bool current = false;
    for (const auto& n : defs[i].names) current = current || n == step;
    step_labels_[i]->setStyleSheet(step == "done" ? "background: #c8f0c8;"
                                   : current      ? "background: #ffd27f; font-weight: bold;"
                                                  : "");
  }
}

// ---------------------------------------------------------------------------
void CellPanel::onPoll() {
  const bool ok = ros::ok();
  if (ok != ros_ok_) {
    ros_ok_ = ok;
    if (!ok) log(Severity::Error, "ROS has shut down: the panel cannot reach the cell any more");
  }
  const bool connected = ok && client_->isServerConnected();
  if (connected != server_connected_ || !server_known_) {
    if (connected)
      log(Severity::Info, server_known_ ? "the supervisor is back (action server " + QString(kBuildAction) + ")"
                                        : "the supervisor is running (action server " + QString(kBuildAction) + ")");
    else if (server_known_)
      log(goal_active_ ? Severity::Error : Severity::Warn,
          goal_active_ ? "lost contact with the supervisor during a build: waiting for it to come back"
                       : "the supervisor stopped (no action server on " + QString(kBuildAction) + ")");
    else
      log(Severity::Warn, "the supervisor is not running (no action server on " + QString(kBuildAction) + ")");
    server_connected_ = connected;
    server_known_ = true;
  }
  supervisor_label_->setText(connected ? (goal_active_ || foreign_active_
                                              ? QString(paused_ ? "paused" : "building") +
                                                    (goal_active_ ? "" : " (started elsewhere)")
                                              : QString("idle, ready"))
                                       : QString("not running"));
  supervisor_label_->setStyleSheet(connected ? "color: #006000;" : "color: #c00000;");

  const bool planner = ok && update_sub_.getNumPublishers() > 0;
  if (planner != planner_present_ || !planner_known_) {
    if (planner_known_ || !planner)
      log(planner ? Severity::Info : Severity::Warn,
          planner ? "the correction planner's parameters are available"
                  : "the correction planner is not running (no dynamic_reconfigure on " + QString(kPlannerNs) + ")");
    planner_present_ = planner;
    planner_known_ = true;
  }
  planner_label_->setText(planner ? "running" : "not running");
  planner_label_->setStyleSheet(planner ? "color: #006000;" : "color: gray;");

  if (!last_robot_state_.isZero() && !robot_silent_logged_ &&
      (ros::WallTime::now() - last_robot_state_).toSec() > 3.0) {
    robot_silent_logged_ = true;
    robot_label_->setText("no state from the RAPID bridge for 3 s");
    laser_label_->setText("unknown");
    laser_label_->setStyleSheet("");
    log(Severity::Warn, "the RAPID bridge has gone silent (no " + QString(kRobotStateTopic) + " for 3 s)");
  }
  updateEnabled();
}

// Reports every display's status in plain words (and on rosout), so a display that cannot
// work (a wrong topic type, a missing frame, a broken URDF) shows up in the operator log.
void CellPanel::onCheckDisplays() {
  rviz::DisplayContext* context = vis_manager_;
  if (!context) return;
  int counts[3] = {0, 0, 0};
  std::function<void(rviz::DisplayGroup*)> walk = [&](rviz::DisplayGroup* group) {
    for (int i = 0; i < group->numDisplays(); ++i) {
      rviz::Display* d = group->getDisplayAt(i);
      if (auto* sub = dynamic_cast<rviz::DisplayGroup*>(d)) walk(sub);
      if (!d->isEnabled()) continue;
      // A display adds its StatusList child only once it reports something: none means OK.
      rviz::StatusList* status = nullptr;
      for (int c = 0; c < d->numChildren() && !status; ++c)
        status = dynamic_cast<rviz::StatusList*>(d->childAt(c));
      const int level = status ? status->getLevel() : rviz::StatusProperty::Ok;
      ++counts[level];
      const QString name = d->getName();
      auto it = display_levels_.find(name);
      if (it != display_levels_.end() && it->second == level) continue;
      const bool was_bad = it != display_levels_.end() && it->second == rviz::StatusProperty::Error;
      display_levels_[name] = level;
      if (level == rviz::StatusProperty::Error) {
        QStringList details;
        for (int c = 0; status && c < status->numChildren(); ++c) {
          auto* child = dynamic_cast<rviz::StatusProperty*>(status->childAt(c));
          if (child && child->getLevel() == rviz::StatusProperty::Error)
            details << child->getName() + ": " + child->getValue().toString();
        }
        log(Severity::Error, "display '" + name + "' has an error: " + details.join("; "));
      } else if (was_bad) {
        log(Severity::Info, "display '" + name + "' works again");
      }
    }
  };
  walk(context->getRootDisplayGroup());
  const QString summary = QString("displays: %1 ok, %2 warning(s), %3 error(s)")
                              .arg(counts[0])
                              .arg(counts[1])
                              .arg(counts[2]);
  if (summary != display_summary_) {
    display_summary_ = summary;
    ROS_INFO_STREAM_NAMED("laam_cell_panel", "CellPanel: " << summary.toStdString());
  }
}

// ---------------------------------------------------------------------------
void CellPanel::onApplyParameters() {
  dynamic_reconfigure::Reconfigure srv;
  QStringList shown;
  for (const auto& p : params_) {
    if (!p.on_server) continue;
    const double si = p.box->value() / p.scale;
    if (p.is_int) {
      dynamic_reconfigure::IntParameter ip;
      ip.name = p.name;
      ip.value = static_cast<int>(std::lround(si));
      srv.request.config.ints.push_back(ip);
    } else {
      dynamic_reconfigure::DoubleParameter dp;
      dp.name = p.name;
      dp.value = si;
      srv.request.config.doubles.push_back(dp);
    }
    shown << p.label + " " + p.box->text();
  }
  const std::string name = std::string(kPlannerNs) + "/set_parameters";
  pending_calls_.insert(name);
  updateEnabled();
  log(Severity::Info, "sending planner parameters: " + shown.join(", "));
  std::weak_ptr<Mailbox> weak = mailbox_;
  std::thread([this, name, srv, weak]() mutable {
    const bool ok = ros::service::exists(name, false) && ros::service::call(name, srv);
    auto config = srv.response.config;
    if (auto m = weak.lock())
      m->post([this, name, ok, config] {
        pending_calls_.erase(name);
        if (ok) {
          parameters_dirty_ = false;
          handleParameterUpdate(config);
          log(Severity::Info, "the planner took the parameters (next plan uses them)");
        } else {
          log(Severity::Error, "the planner did not take the parameters: " + QString::fromStdString(name) +
                                   " did not answer");
        }
        updateEnabled();
      });
  }).detach();
}

void CellPanel::onRevertParameters() {
  parameters_dirty_ = false;
  log(Severity::Info, "planner parameters: showing the planner's values again");
  // The latched parameter_updates topic is re-read by resubscribing.
  update_sub_ = nh_.subscribe<dynamic_reconfigure::Config>(
      std::string(kPlannerNs) + "/parameter_updates", 1,
      [this, weak = std::weak_ptr<Mailbox>(mailbox_)](const dynamic_reconfigure::Config::ConstPtr& msg) {
        if (auto m = weak.lock()) m->post([this, msg] { handleParameterUpdate(*msg); });
      });
  updateEnabled();
}

void CellPanel::onParameterEdited() {
  parameters_dirty_ = true;
  updateEnabled();
  Q_EMIT configChanged();
}

void CellPanel::onBrowsePartFile() {
  const QString f = QFileDialog::getOpenFileName(this, "Part to build", part_file_->text(),
                                                 "STL files (*.stl *.STL);;All files (*)");
  if (!f.isEmpty()) part_file_->setText(f);
}

void CellPanel::onSettingEdited() {
  const double h = layer_height_->value();
  const double layers = h > 0 ? cycle_height_->value() / h : 0;
  cycle_layers_label_->setText(QString("= %1 layers").arg(layers, 0, 'f', std::fabs(layers - std::round(layers)) < 1e-6 ? 0 : 1));
  Q_EMIT configChanged();
}

// ---------------------------------------------------------------------------
// Settings in the .rviz file, SI (metres) like everything else the cell stores.
void CellPanel::save(rviz::Config config) const {
  rviz::Panel::save(config);
  config.mapSetValue("PartFile", part_file_->text());
  config.mapSetValue("LayerHeight_m", layer_height_->value() / 1000.0);
  config.mapSetValue("CycleHeight_m", cycle_height_->value() / 1000.0);
  config.mapSetValue("TotalHeight_m", total_height_->value() / 1000.0);
  config.mapSetValue("Correction", correction_->isChecked());
  config.mapSetValue("Seed", seed_->value());
  rviz::Config planner = config.mapMakeChild("Planner");
  for (const auto& p : params_) planner.mapSetValue(QString::fromStdString(p.name), p.box->value() / p.scale);
}

void CellPanel::load(const rviz::Config& config) {
  rviz::Panel::load(config);
  QString s;
  float f;
  int i;
  bool b;
  if (config.mapGetString("PartFile", &s)) part_file_->setText(s);
  if (config.mapGetFloat("LayerHeight_m", &f)) layer_height_->setValue(f * 1000.0);
  if (config.mapGetFloat("CycleHeight_m", &f)) cycle_height_->setValue(f * 1000.0);
  if (config.mapGetFloat("TotalHeight_m", &f)) total_height_->setValue(f * 1000.0);
  if (config.mapGetBool("Correction", &b)) correction_->setChecked(b);
  if (config.mapGetInt("Seed", &i)) seed_->setValue(i);
  const rviz::Config planner = config.mapGetChild("Planner");
  bool any = false;
  for (auto& p : params_) {
    QVariant v;
    if (planner.mapGetValue(QString::fromStdString(p.name), &v) && v.canConvert<double>()) {
      const QSignalBlocker block(p.box);
      p.box->setValue(v.toDouble() * p.scale);
      any = true;
    }
  }
  // Saved planner values differ from what a running planner uses until Apply is pressed.
  parameters_dirty_ = any;
  updateEnabled();
}

}  // namespace laam_correction

PLUGINLIB_EXPORT_CLASS(laam_correction::CellPanel, rviz::Panel)
