// RapidBridge: runs tool paths on an ABB IRC5 (or the controller emulator) and publishes the
// robot's state. Thin: validation, RAPID generation, RWS and EGM live in laam_core / laam_abb.
//
// Interfaces (docs/rapid_bridge.md):
//   ~execute            laam_correction/ExecuteProgramAction  run one program (main interface):
//                       goal ToolPath, feedback state/program/elapsed, result outcome; cancel =
//                       stop + laser off; a goal while one runs is aborted, never queued
//   ~program            laam_correction/ToolPath in   the same request without a result (compat)
//   ~stop               std_srvs/Trigger            stop the running program, laser off
//   /joint_states       sensor_msgs/JointState out  joint_1..6 + positioner_joint_1/2, rad (EGM)
//   /laam/robot/state   laam_correction/RobotState  execution, laser, program, egm_ok, rws_ok,
//                                                   last_event (outcome of every request)
//   /clock              rosgraph_msgs/Clock          controller clock (only with ~publish_clock)
#include <actionlib/server/action_server.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_srvs/Trigger.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "laam_correction/ExecuteProgramAction.h"
#include "laam_correction/RobotState.h"
#include "laam_correction/ToolPath.h"
#include "laam_correction/abb/egm_receiver.hpp"
#include "laam_correction/abb/rapid/program_validator.hpp"
#include "laam_correction/abb/rapid/rapid_print_config.hpp"
#include "laam_correction/abb/rapid/rapid_writer.hpp"
#include "laam_correction/abb/rws_client.hpp"
#include "ros_support/toolpath_conversions.hpp"

namespace laam_correction {
namespace {

// ROS parameters as a source for laam::readRapidPrintOptions: an absent key keeps the default,
// a key of the wrong type is an error (not silently the default).
struct RosParamSource {
  ros::NodeHandle& nh;
  template <class T>
  bool get(const std::string& key, T& value) {
    if (!nh.hasParam(key)) return false;
    if (!nh.getParam(key, value))
      throw std::invalid_argument("RapidBridge: ~" + key + " has the wrong type (see config/bridge.yaml)");
    return true;
  }
};

}  // namespace

class RapidBridgeNodelet : public nodelet::Nodelet {
 public:
  ~RapidBridgeNodelet() override;

 private:
  using ExecuteServer = actionlib::ActionServer<laam_correction::ExecuteProgramAction>;
  using GoalHandle = ExecuteServer::GoalHandle;

  struct Job {
    std::string kind;
    std::vector<laam::RapidModule> modules;
    std::size_t tracks = 0;
    std::optional<GoalHandle> goal;  // set for ~execute goals, empty for ~program requests
    bool cancelled = false;          // the goal was cancelled before the worker started it
  };
  // How a request ended (RobotState.last_event and the action result).
  struct Outcome {
    std::string text;
    bool error = false;      // a fault, a controller error or not started
    bool finished = false;   // the program ran to its end by itself
    bool laser_off = false;  // the controller reported the laser output 0 afterwards
  };

  void onInit() override;
  void loadParameters(ros::NodeHandle& pnh);
  // Validates a request and generates its RAPID; returns the rejection reason ("" = accepted).
  std::string prepareJob(const laam_correction::ToolPath& msg, Job* job);
  // Hands a prepared job to the worker; returns "" or the name of the program still running.
  std::string enqueue(Job&& job);
  static std::string requestLabel(const laam_correction::ToolPath& msg);
  void programCallback(const laam_correction::ToolPath::ConstPtr& msg);
  void goalCallback(GoalHandle goal);
  void cancelCallback(GoalHandle goal);
  bool stopService(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void egmLoop();
  void workerLoop();
  Outcome runJob(const Job& job);
  void feedback(const std::string& state);
  // Laser (and scan trigger) off, program stopped; retries while the link is down, up to
  // fault_retry_time. Returns a sentence saying what was achieved.
  std::string safeStop(const std::string& why, bool* laser_off_confirmed);
  bool laserOff(std::string* error);
  void refreshStatus(bool with_panel);
  void event(const std::string& text, bool error = false);
  void publishState();
  ros::Time stampNow();

  // Parameters (units in docs/rapid_bridge.md and the ROS param comments below).
  laam::RwsOptions rws_options_;
  int egm_port_ = 6510;
  std::string egm_bind_address_ = "0.0.0.0";
  double egm_timeout_ = 0.5;       // s (wall), no EgmRobot for this long = stream lost
  bool require_egm_ = true;        // refuse to start without a live EGM stream
  bool require_motors_on_ = true;  // refuse to start unless ctrlstate is motoron
  double poll_period_ = 0.02;      // s (wall), execution / output polling while running
  double status_period_ = 0.5;     // s (wall), panel / output polling while idle
  double start_grace_ = 1.0;       // s (wall), "stopped" this long after start = finished
  double fault_retry_time_ = 5.0;  // s (wall), keep trying to stop / switch off after a fault
  double max_program_duration_ = 0.0;  // s (wall), 0 = no limit
  double feedback_period_ = 0.1;   // s (wall), action feedback while a program runs
  bool laser_state_from_egm_ = false;
  int egm_laser_signal_ = 0;
  int egm_scan_signal_ = 1;
  bool publish_clock_ = false;
  bool stamp_with_controller_time_ = false;
  std::vector<std::string> joint_names_;
  laam::ProgramLimits limits_;
  laam::RapidPrintOptions print_options_;
  laam::RapidScanOptions scan_options_;

  ros::Subscriber program_sub_;
  ros::ServiceServer stop_srv_;
  ros::Publisher joint_pub_, state_pub_, clock_pub_;
  ros::WallTimer state_timer_;
  std::unique_ptr<ExecuteServer> action_server_;

  std::unique_ptr<laam::RwsClient> rws_;
  std::unique_ptr<laam::EgmReceiver> egm_;
  std::thread egm_thread_, worker_thread_;
  std::atomic<bool> shutdown_{false};
  std::atomic<bool> stop_requested_{false};

  // Lock order: actionlib's server lock (held around goal / cancel callbacks) before mutex_;
  // goal handles are therefore never used while mutex_ is held.
  std::mutex mutex_;  // guards everything below
  std::condition_variable job_cv_, done_cv_;
  std::optional<Job> pending_;
  bool busy_ = false;
  std::optional<GoalHandle> current_goal_;  // goal of the running job
  bool cancel_requested_ = false;           // the running goal was cancelled
  ros::Time job_started_;                   // ROS time the running job was taken up
  std::size_t jobs_done_ = 0;
  std::string last_stop_result_;
  laam_correction::RobotState state_;
  bool egm_alive_ = false;
  bool have_clock_ = false;
  ros::Time last_controller_time_;
  ros::Time last_clock_published_;
};

// ---------------------------------------------------------------------------------------------

void RapidBridgeNodelet::onInit() {
  ros::NodeHandle nh = getNodeHandle();
  ros::NodeHandle pnh = getPrivateNodeHandle();
  loadParameters(pnh);

  joint_pub_ = nh.advertise<sensor_msgs::JointState>("/joint_states", 50);
  state_pub_ = nh.advertise<laam_correction::RobotState>("/laam/robot/state", 10, /*latch=*/true);
  if (publish_clock_) clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 50);

  state_.controller_state = "unknown";
  state_.operation_mode = "unknown";
  state_.execution_state = "unknown";
  state_.last_event = "bridge started";

  rws_ = std::make_unique<laam::RwsClient>(rws_options_);
  egm_ = std::make_unique<laam::EgmReceiver>(egm_port_, egm_bind_address_);
  NODELET_INFO("RapidBridge: RWS http://%s:%d (user \"%s\"), EGM UDP %s:%d, publish_clock %s",
               rws_options_.host.c_str(), rws_options_.port, rws_options_.user.c_str(),
               egm_bind_address_.c_str(), egm_->port(), publish_clock_ ? "true" : "false");

  egm_thread_ = std::thread([this] { egmLoop(); });
  worker_thread_ = std::thread([this] { workerLoop(); });
  // Wall timer: with use_sim_time, ROS time only moves while the controller streams.
  state_timer_ = nh.createWallTimer(ros::WallDuration(0.1), [this](const ros::WallTimerEvent&) {
    publishState();
  });
  program_sub_ = pnh.subscribe("program", 2, &RapidBridgeNodelet::programCallback, this);
  stop_srv_ = pnh.advertiseService("stop", &RapidBridgeNodelet::stopService, this);
  // ActionServer (not SimpleActionServer): goal and cancel callbacks only hand work to the
  // worker thread, so the nodelet's callback queue never blocks on a running program.
  action_server_ = std::make_unique<ExecuteServer>(
      pnh, "execute", [this](GoalHandle g) { goalCallback(g); },
      [this](GoalHandle g) { cancelCallback(g); }, /*auto_start=*/false);
  action_server_->start();
}

void RapidBridgeNodelet::loadParameters(ros::NodeHandle& pnh) {
  // RWS 1.0 connection.
  pnh.param<std::string>("host", rws_options_.host, "127.0.0.1");  // controller IP / name
  pnh.param("port", rws_options_.port, 80);                        // RWS 1.0 HTTP port
  pnh.param<std::string>("user", rws_options_.user, "Default User");
  pnh.param<std::string>("password", rws_options_.password, "robotics");
  pnh.param<std::string>("task", rws_options_.task, "T_ROB1");     // RAPID motion task
  pnh.param<std::string>("mastership_domain", rws_options_.mastership_domain, "rapid");
  pnh.param("connect_timeout", rws_options_.connect_timeout, 2.0);  // s
  pnh.param("request_timeout", rws_options_.request_timeout, 5.0);  // s
  // EGM (the controller's UdpUc device points at this port).
  pnh.param("egm_port", egm_port_, 6510);                                  // UDP port
  pnh.param<std::string>("egm_bind_address", egm_bind_address_, "0.0.0.0");
  pnh.param("egm_timeout", egm_timeout_, 0.5);                              // s (wall)
  pnh.param("require_egm", require_egm_, true);
  pnh.param("require_motors_on", require_motors_on_, true);
  // Supervision periods.
  pnh.param("poll_period", poll_period_, 0.02);            // s (wall)
  pnh.param("status_period", status_period_, 0.5);         // s (wall)
  pnh.param("start_grace", start_grace_, 1.0);             // s (wall)
  pnh.param("fault_retry_time", fault_retry_time_, 5.0);   // s (wall)
  pnh.param("max_program_duration", max_program_duration_, 0.0);  // s (wall), 0 = none
  pnh.param("feedback_period", feedback_period_, 0.1);              // s (wall), action feedback
  // Simulation: take RobotState.laser_on from the EGM test signals the controller emulator sends
  // (its outputs at the EGM rate, stamped with the controller clock) instead of RWS polling, which
  // is 0.2 s of controller time late at time scale 10. Never on a real IRC5.
  pnh.param("laser_state_from_egm", laser_state_from_egm_, false);
  pnh.param("egm_laser_signal", egm_laser_signal_, 0);  // index into EgmRobot.testSignals
  pnh.param("egm_scan_trigger_signal", egm_scan_signal_, 1);  // index into EgmRobot.testSignals (with laser_state_from_egm)
  // Time.
  pnh.param("publish_clock", publish_clock_, false);
  pnh.param("stamp_with_controller_time", stamp_with_controller_time_, publish_clock_);
  joint_names_ = {"joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6",
                  "positioner_joint_1", "positioner_joint_2"};
  pnh.param("joint_names", joint_names_, joint_names_);  // 6 robot + external axes, EGM order
  // Validation: work envelope (m, workpiece frame) and speed limits (m/s).
  std::vector<double> emin{limits_.envelope_min.x(), limits_.envelope_min.y(), limits_.envelope_min.z()};
  std::vector<double> emax{limits_.envelope_max.x(), limits_.envelope_max.y(), limits_.envelope_max.z()};
  pnh.param("envelope_min", emin, emin);  // [x, y, z] m
  pnh.param("envelope_max", emax, emax);  // [x, y, z] m
  if (emin.size() != 3 || emax.size() != 3)
    throw std::invalid_argument("RapidBridge: ~envelope_min / ~envelope_max need 3 values (m)");
  limits_.envelope_min = laam::Point3(emin[0], emin[1], emin[2]);
  limits_.envelope_max = laam::Point3(emax[0], emax[1], emax[2]);
  pnh.param("min_speed", limits_.min_speed, limits_.min_speed);                     // m/s
  pnh.param("max_deposition_speed", limits_.max_deposition_speed, limits_.max_deposition_speed);  // m/s
  pnh.param("max_travel_speed", limits_.max_travel_speed, limits_.max_travel_speed);  // m/s
  laam::checkProgramLimits(limits_);
  // RAPID generation (docs/rapid.md).
  // RAPID generation (docs/rapid.md): travel, laser switching, tool and work object, read by the
  // same reader laam_experiment uses on config/bridge.yaml (rapid_print_config.hpp).
  RosParamSource params{pnh};
  laam::readRapidPrintOptions(params, print_options_, "RapidBridge");
  pnh.param<std::string>("scan_trigger_output", scan_options_.scan_trigger_output, "doScanTrigger");
  pnh.param("scan_speed", scan_options_.scan_speed, scan_options_.scan_speed);  // m/s
  scan_options_.tool.head_offset = laam::readVector3(
      params, "scanner_tool_offset", scan_options_.tool.head_offset, "RapidBridge");  // m, ABB tool0
  scan_options_.tool.orientation = laam::readQuaternion(
      params, "scanner_tool_orientation", scan_options_.tool.orientation, "RapidBridge");
  // One payload on the flange (head + scanner): the same load in both tooldata.
  scan_options_.tool.mass = print_options_.tool.mass;
  scan_options_.tool.centre_of_gravity = print_options_.tool.centre_of_gravity;
  scan_options_.tool.inertia = print_options_.tool.inertia;
  scan_options_.wobj = print_options_.wobj;
  scan_options_.travel_speed = print_options_.travel_speed;
  scan_options_.approach_height = print_options_.approach_height;
  scan_options_.retract_height = print_options_.retract_height;
  scan_options_.laser_output = print_options_.laser_output;
}

RapidBridgeNodelet::~RapidBridgeNodelet() {
  state_timer_.stop();
  program_sub_.shutdown();
  stop_srv_.shutdown();
  bool was_busy = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    was_busy = busy_;
  }
  stop_requested_ = true;
  shutdown_ = true;
  job_cv_.notify_all();
  // The worker sees shutdown_, stops the program and switches the laser off itself, and ends
  // the running goal (aborted, with the outcome) and a pending one.
  if (worker_thread_.joinable()) worker_thread_.join();
  if (!was_busy && rws_) {
    std::string error;
    laserOff(&error);  // also when idle: never leave the cell with the beam on
  }
  if (egm_thread_.joinable()) egm_thread_.join();
  std::optional<GoalHandle> goal;
  std::optional<Job> job;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    goal = std::move(current_goal_);
    job = std::move(pending_);
    current_goal_.reset();
    pending_.reset();
  }
  // Destroyed outside mutex_: the last handle of a goal takes actionlib's lock (lock order).
  goal.reset();
  job.reset();
  action_server_.reset();  // after the goal handles: they refer to the server
}

// ---------------------------------------------------------------------------------------------

ros::Time RapidBridgeNodelet::stampNow() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (stamp_with_controller_time_ && have_clock_) return last_controller_time_;
  return ros::Time::now();
}

void RapidBridgeNodelet::event(const std::string& text, bool error) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    state_.last_event = text;
  }
  if (error)
    NODELET_ERROR("RapidBridge: %s", text.c_str());
  else
    NODELET_INFO("RapidBridge: %s", text.c_str());
  publishState();
}

void RapidBridgeNodelet::publishState() {
  if (shutdown_) return;
  auto msg = boost::make_shared<laam_correction::RobotState>();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    *msg = state_;
    msg->egm_ok = egm_alive_;
    msg->header.stamp = stamp_with_controller_time_ && have_clock_ ? last_controller_time_
                                                                    : ros::Time::now();
  }
  state_pub_.publish(laam_correction::RobotState::ConstPtr(msg));
}

void RapidBridgeNodelet::egmLoop() {
  bool was_alive = false;
  while (!shutdown_) {
    std::optional<laam::EgmState> s;
    try {
      s = egm_->receive(0.05);
    } catch (const std::exception& e) {
      NODELET_ERROR_THROTTLE(5.0, "RapidBridge: EGM receive failed: %s", e.what());
    }
    const bool alive = egm_->streamAlive(egm_timeout_);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      egm_alive_ = alive;
    }
    if (alive != was_alive) {
      if (alive)
        NODELET_INFO("RapidBridge: EGM stream up");
      else
        NODELET_WARN("RapidBridge: EGM stream lost (no EgmRobot for %.3f s)", egm_timeout_);
      was_alive = alive;
    }
    if (!s) continue;
    ros::Time controller_time;
    if (s->has_clock) {
      controller_time = ros::Time(static_cast<uint32_t>(s->clock_sec), s->clock_usec * 1000u);
      std::lock_guard<std::mutex> lock(mutex_);
      last_controller_time_ = controller_time;
      have_clock_ = true;
    }
    if (publish_clock_ && s->has_clock) {
      // ROS time must not run backwards (a controller restart resets its clock).
      if (controller_time > last_clock_published_) {
        auto clock = boost::make_shared<rosgraph_msgs::Clock>();
        clock->clock = controller_time;
        clock_pub_.publish(rosgraph_msgs::Clock::ConstPtr(clock));
        last_clock_published_ = controller_time;
      } else if (controller_time < last_clock_published_) {
        NODELET_WARN_THROTTLE(5.0, "RapidBridge: controller clock went backwards; /clock held");
      }
    }
    if (laser_state_from_egm_) {
      auto signal = [&](int index) -> std::optional<bool> {
        if (index < 0 || static_cast<std::size_t>(index) >= s->test_signals.size()) return std::nullopt;
        return s->test_signals[index] > 0.5;
      };
      const auto laser = signal(egm_laser_signal_), scan = signal(egm_scan_signal_);
      bool changed = false;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (laser && state_.laser_on != *laser) {
          state_.laser_on = *laser;
          changed = true;
        }
        if (scan && state_.scan_trigger != *scan) {
          state_.scan_trigger = *scan;
          changed = true;
        }
      }
      if (changed) publishState();  // stamped with this message's controller time
    }
    auto js = boost::make_shared<sensor_msgs::JointState>();
    js->header.stamp = stamp_with_controller_time_ && s->has_clock ? controller_time : ros::Time::now();
    const std::size_t n = std::min(joint_names_.size(), s->joints.size() + s->external_joints.size());
    js->name.assign(joint_names_.begin(), joint_names_.begin() + n);
    for (std::size_t i = 0; i < n; ++i)
      js->position.push_back(i < s->joints.size() ? s->joints[i] : s->external_joints[i - s->joints.size()]);
    joint_pub_.publish(sensor_msgs::JointState::ConstPtr(js));
  }
}

// ---------------------------------------------------------------------------------------------

std::string RapidBridgeNodelet::requestLabel(const laam_correction::ToolPath& msg) {
  return "program request (" + (msg.kind.empty() ? std::string("?") : msg.kind) + ", cycle " +
         std::to_string(msg.cycle) + ", " + std::to_string(msg.segments.size()) + " segments)";
}

std::string RapidBridgeNodelet::prepareJob(const laam_correction::ToolPath& msg, Job* job) {
  laam::ToolPath path = fromToolPathMsg(msg);
  if (!msg.header.frame_id.empty() && msg.header.frame_id != "workpiece")
    return "frame '" + msg.header.frame_id + "' is not 'workpiece'";
  job->kind = msg.kind;
  const bool scan = msg.kind == "scan";
  if (!scan && msg.kind != "nominal" && msg.kind != "correction")
    return "kind must be nominal, correction or scan";
  laam::ValidationResult r = scan ? laam::validateScanPath(path, scan_options_.scan_speed, limits_)
                                  : laam::validatePrintPath(path, limits_);
  if (r) r = laam::validateApproachRetract(path, print_options_.approach_height,
                                           print_options_.retract_height, limits_);
  if (!r) return r.reason;
  try {
    if (scan) {
      std::vector<laam::ScanPass> passes;
      for (const auto& s : path.segments) passes.push_back({s.start, s.end});
      job->modules = laam::generateRapidScanProgram(passes, scan_options_);
      job->tracks = 0;
    } else {
      job->modules = laam::generateRapidPrintProgram(path, print_options_);
      job->tracks = laam::countDepositionTracks(path);
    }
  } catch (const std::exception& e) {
    return std::string("RAPID generation failed: ") + e.what();
  }
  r = laam::validateRapidLaserSwitching(job->modules, print_options_.laser_output, job->tracks,
                                        print_options_.laser_switching);
  return r ? std::string() : r.reason;
}

std::string RapidBridgeNodelet::enqueue(Job&& job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // One program at a time: queueing would run a path planned for an older part state.
    if (busy_ || pending_) return state_.program.empty() ? "a program" : state_.program;
    pending_ = std::move(job);
  }
  job_cv_.notify_all();
  return {};
}

void RapidBridgeNodelet::programCallback(const laam_correction::ToolPath::ConstPtr& msg) {
  Job job;
  std::string reason = prepareJob(*msg, &job);
  if (reason.empty()) {
    const std::string running = enqueue(std::move(job));
    if (!running.empty()) reason = running + " is still running";
  }
  if (!reason.empty()) event("rejected " + requestLabel(*msg) + ": " + reason, true);
}

void RapidBridgeNodelet::goalCallback(GoalHandle goal) {
  const auto request = goal.getGoal();
  goal.setAccepted("validating");
  laam_correction::ExecuteProgramFeedback fb;
  fb.state = "validating";
  goal.publishFeedback(fb);
  Job job;
  std::string reason = shutdown_ ? std::string("the bridge is shutting down") : prepareJob(request->path, &job);
  if (reason.empty()) {
    job.goal = goal;
    const std::string running = enqueue(std::move(job));
    if (!running.empty()) reason = running + " is still running";
  }
  if (reason.empty()) return;  // the worker ends the goal
  // Rejected: nothing was sent to the controller for it.
  const std::string text = "rejected " + requestLabel(request->path) + ": " + reason;
  event(text, true);
  laam_correction::ExecuteProgramResult result;
  result.success = false;
  result.message = text;
  result.laser_off_confirmed = false;  // nothing ran; the controller was not asked
  goal.setAborted(result, text);
}

void RapidBridgeNodelet::cancelCallback(GoalHandle goal) {
  // Only flags here (this runs on the nodelet's callback queue); the worker stops the program,
  // switches the laser off and ends the goal as preempted with the outcome.
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_ && pending_->goal && *pending_->goal == goal) {
      pending_->cancelled = true;
    } else if (busy_ && current_goal_ && *current_goal_ == goal) {
      cancel_requested_ = true;
      stop_requested_ = true;
    }
  }
  job_cv_.notify_all();
}

bool RapidBridgeNodelet::stopService(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!busy_ && !pending_) {
    lock.unlock();
    std::string error;
    res.success = laserOff(&error);
    res.message = res.success ? "no program running; laser output off" : "laser off failed: " + error;
    event("stop requested while idle: " + res.message, !res.success);
    return true;
  }
  if (!busy_) {  // the request had not started yet: nothing was sent for it
    std::optional<Job> job = std::move(pending_);
    pending_.reset();
    lock.unlock();
    std::string error;
    res.success = laserOff(&error);
    res.message = "pending program cancelled before start; laser output " +
                  std::string(res.success ? "off" : "off failed: " + error);
    event(res.message, !res.success);
    if (job && job->goal) {
      laam_correction::ExecuteProgramResult result;
      result.message = "stop requested: " + res.message;
      result.program = job->modules.empty() ? std::string() : job->modules.front().name;
      result.laser_off_confirmed = res.success;
      job->goal->setAborted(result, result.message);
    }
    return true;
  }
  const std::size_t done_before = jobs_done_;
  stop_requested_ = true;
  const bool finished = done_cv_.wait_for(
      lock, std::chrono::duration<double>(fault_retry_time_ + 2.0 * rws_options_.request_timeout + 1.0),
      [&] { return jobs_done_ != done_before || !busy_; });
  res.success = finished && last_stop_result_.find("laser off") != std::string::npos &&
                last_stop_result_.find("NOT") == std::string::npos;
  res.message = finished ? last_stop_result_ : "stop requested; the bridge has not confirmed it yet";
  return true;
}

// ---------------------------------------------------------------------------------------------

bool RapidBridgeNodelet::laserOff(std::string* error) {
  bool ok = true;
  for (const std::string& signal : {print_options_.laser_output, scan_options_.scan_trigger_output}) {
    try {
      rws_->setDigitalSignal(signal, false);
    } catch (const std::exception& e) {
      ok = false;
      if (error) *error += std::string(error->empty() ? "" : "; ") + e.what();
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (ok) {
    state_.laser_on = false;
    state_.scan_trigger = false;
  }
  state_.rws_ok = ok;
  return ok;
}

std::string RapidBridgeNodelet::safeStop(const std::string& why, bool* laser_off_confirmed) {
  // Laser first (the beam is the hazard), then the program, then the laser again: a path
  // trigger may have fired between the first switch-off and the stop.
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration<double>(fault_retry_time_);
  bool stopped = false, confirmed = false, laser_off = false;  // stop accepted / state stopped
  std::string error;
  for (int attempt = 0;; ++attempt) {
    error.clear();
    laserOff(&error);
    if (!stopped) {
      try {
        rws_->stop();
        stopped = true;
      } catch (const laam::RwsError& e) {
        if (e.httpStatus() == 403) {  // a controller that wants mastership for stop
          try {
            rws_->requestMastership();
            rws_->stop();
            stopped = true;
          } catch (const std::exception& e2) {
            error += std::string("; stop: ") + e2.what();
          }
          try {
            rws_->releaseMastership();
          } catch (...) {
          }
        } else {
          error += std::string("; stop: ") + e.what();
        }
      }
    }
    if (stopped && !confirmed) {
      // The stop is accepted at once; the robot then decelerates: only "stopped" counts.
      try {
        confirmed = rws_->executionState() == "stopped";
      } catch (const std::exception& e) {
        error += std::string("; execution state: ") + e.what();
      }
    }
    std::string off_error;
    laser_off = laserOff(&off_error);
    if (!off_error.empty()) error += "; " + off_error;
    if ((confirmed && laser_off) || std::chrono::steady_clock::now() >= deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(stopped ? 50 : 200));
  }
  std::string result = why + ": program " + (confirmed ? "stopped" : "NOT confirmed stopped") +
                       ", laser off " + (laser_off ? "confirmed" : "NOT confirmed");
  if (!(confirmed && laser_off)) result += " (" + error + ")";
  if (laser_off_confirmed) *laser_off_confirmed = laser_off;
  return result;
}

void RapidBridgeNodelet::refreshStatus(bool with_panel) {
  bool ok = true;
  std::string exec, ctrl, mode;
  std::optional<bool> laser, scan;
  try {
    exec = rws_->executionState();
    laser = rws_->digitalSignal(print_options_.laser_output);
    scan = rws_->digitalSignal(scan_options_.scan_trigger_output);
    if (with_panel) {
      ctrl = rws_->controllerState();
      mode = rws_->operationMode();
    }
  } catch (const std::exception& e) {
    ok = false;
    NODELET_WARN_THROTTLE(5.0, "RapidBridge: RWS status poll failed: %s", e.what());
  }
  std::lock_guard<std::mutex> lock(mutex_);
  state_.rws_ok = ok;
  if (!exec.empty()) state_.execution_state = exec;
  if (laser) state_.laser_on = *laser;
  if (scan) state_.scan_trigger = *scan;
  if (!ctrl.empty()) state_.controller_state = ctrl;
  if (!mode.empty()) state_.operation_mode = mode;
}

void RapidBridgeNodelet::workerLoop() {
  while (!shutdown_) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      job_cv_.wait_for(lock, std::chrono::duration<double>(status_period_),
                       [&] { return shutdown_ || pending_.has_value(); });
      if (shutdown_) break;
      if (!pending_) {
        lock.unlock();
        refreshStatus(true);
        publishState();
        continue;
      }
      job = std::move(*pending_);
      pending_.reset();
      if (!job.cancelled) {
        busy_ = true;
        stop_requested_ = false;
        cancel_requested_ = false;
        current_goal_ = job.goal;
        job_started_ = ros::Time::now();
        state_.program = job.modules.front().name;
      }
    }
    const std::string program = job.modules.front().name;
    const ros::Time started = ros::Time::now();
    Outcome outcome;
    bool cancelled = job.cancelled;
    if (cancelled) {  // cancelled before it started: nothing was sent for it
      std::string error;
      outcome.laser_off = laserOff(&error);
      outcome.text = "program " + program + " cancelled before start; laser output off " +
                     (outcome.laser_off ? "confirmed" : "NOT confirmed (" + error + ")");
      outcome.error = !outcome.laser_off;
      event(outcome.text, outcome.error);
    } else {
      outcome = runJob(job);
      std::lock_guard<std::mutex> lock(mutex_);
      cancelled = cancel_requested_;
      busy_ = false;
      current_goal_.reset();
      ++jobs_done_;
    }
    done_cv_.notify_all();
    if (job.goal) {  // never with mutex_ held (lock order, see mutex_)
      laam_correction::ExecuteProgramResult result;
      result.success = outcome.finished && outcome.laser_off && !outcome.error;
      result.message = outcome.text;
      result.program = program;
      result.laser_off_confirmed = outcome.laser_off;
      result.duration = std::max(0.0, (ros::Time::now() - started).toSec());
      for (const auto& m : job.modules) {  // what the controller ran, for the build record
        result.module_names.push_back(m.name);
        result.module_texts.push_back(m.text);
      }
      if (result.success)
        job.goal->setSucceeded(result, outcome.text);
      else if (cancelled)
        job.goal->setCanceled(result, outcome.text);
      else
        job.goal->setAborted(result, outcome.text);
    }
  }
  // Shutdown: a goal that never started ends too (the running one ended in runJob above).
  std::optional<Job> job;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job = std::move(pending_);
    pending_.reset();
  }
  if (job && job->goal) {
    laam_correction::ExecuteProgramResult result;
    result.message = "program " + job->modules.front().name + " not started: ROS shutdown";
    result.program = job->modules.front().name;
    job->goal->setAborted(result, result.message);
  }
}

void RapidBridgeNodelet::feedback(const std::string& state) {
  std::optional<GoalHandle> goal;
  laam_correction::ExecuteProgramFeedback fb;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    goal = current_goal_;
    fb.program = state_.program;
    fb.elapsed = std::max(0.0, (ros::Time::now() - job_started_).toSec());
  }
  fb.state = state;
  if (goal) goal->publishFeedback(fb);
}

RapidBridgeNodelet::Outcome RapidBridgeNodelet::runJob(const Job& job) {
  const std::string program = job.modules.front().name;
  Outcome out;
  auto finish = [&](const std::string& text, bool error) {
    out.text = text;
    out.error = error;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_stop_result_ = text;
    }
    event(text, error);
    return out;
  };
  // Not started: outputs off anyway, so that the result can say the laser is off.
  auto notStarted = [&](std::string text) {
    std::string off_error;
    out.laser_off = laserOff(&off_error);
    if (!out.laser_off) text += "; laser off NOT confirmed (" + off_error + ")";
    return finish(text, true);
  };
  // Before anything is sent: the controller must be able to run it.
  bool egm_alive = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    egm_alive = egm_alive_;
  }
  if (require_egm_ && !egm_alive)
    return notStarted("program " + program + " not started: no EGM stream (joint states) from the controller");
  std::vector<std::string> loaded;  // modules loaded so far (unloaded again on failure)
  int elog_before = -1;
  try {
    if (require_motors_on_) {
      const std::string ctrl = rws_->controllerState();
      if (ctrl != "motoron")
        return notStarted("program " + program + " not started: controller state is " + ctrl + ", not motoron");
    }
    for (const auto& e : rws_->eventLog(0)) elog_before = std::max(elog_before, e.sequence);
    feedback("uploading");
    event("uploading " + program + " (" + std::to_string(job.modules.size()) + " module(s), " +
          std::to_string(job.tracks) + " laser track(s))");
    for (const auto& m : job.modules) rws_->uploadFile(m.name + ".mod", m.text);
    rws_->requestMastership();
    try {
      for (const auto& m : job.modules) {
        rws_->loadModule(m.name + ".mod", true);
        loaded.push_back(m.name);
      }
      rws_->resetProgramPointer();
      rws_->setDigitalSignal(print_options_.laser_output, false);
      rws_->setDigitalSignal(scan_options_.scan_trigger_output, false);
      if (stop_requested_ || shutdown_) throw std::runtime_error("stop requested before start");
      rws_->start();
    } catch (...) {
      try {
        rws_->releaseMastership();
      } catch (...) {
      }
      throw;
    }
    rws_->releaseMastership();
  } catch (const std::exception& e) {
    std::string text = "program " + program + " not started: " + e.what();
    try {  // the controller's own reason (a load error names the line)
      for (const auto& m : rws_->eventLog(0))
        if (m.sequence > elog_before && m.msgtype == "3") {
          text += "; controller: " + m.title + (m.description.empty() ? "" : " - " + m.description);
          break;
        }
    } catch (...) {
    }
    std::string off_error;
    out.laser_off = laserOff(&off_error);
    if (!loaded.empty()) {
      try {
        rws_->requestMastership();
        for (const auto& m : loaded) rws_->unloadModule(m);
        rws_->releaseMastership();
      } catch (...) {
      }
    }
    if (!out.laser_off) text += "; laser off NOT confirmed (" + off_error + ")";
    return finish(text, true);
  }
  event("running " + program);
  feedback("running");

  // Supervise until the program stops by itself, is stopped, or a fault ends it.
  const auto started = std::chrono::steady_clock::now();
  auto last_feedback = started;
  const bool watch_scan = job.kind == "scan";
  bool seen_running = false;
  std::string fault;
  std::string outcome;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_period_));
    if (shutdown_) {
      fault = "ROS shutdown";
      break;
    }
    if (stop_requested_) {
      fault = "stop requested";
      break;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!egm_alive_) fault = "EGM stream lost (no EgmRobot for " + std::to_string(egm_timeout_) + " s)";
    }
    if (!fault.empty()) break;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - started).count();
    if (max_program_duration_ > 0.0 && elapsed > max_program_duration_) {
      fault = "program ran longer than max_program_duration";
      break;
    }
    std::string exec;
    bool changed = false;
    try {
      exec = rws_->executionState();
      const bool laser = rws_->digitalSignal(print_options_.laser_output);  // always: safety
      // The scan trigger only in scan programs (one request less per poll in prints).
      const bool scan = watch_scan && rws_->digitalSignal(scan_options_.scan_trigger_output);
      std::lock_guard<std::mutex> lock(mutex_);
      const bool egm_owned = laser_state_from_egm_;  // the EGM loop owns laser_on and scan_trigger
      changed = state_.execution_state != exec || (!egm_owned && (state_.laser_on != laser || state_.scan_trigger != scan));
      state_.execution_state = exec;
      if (!egm_owned) {
        state_.laser_on = laser;
        state_.scan_trigger = scan;
      }
      state_.rws_ok = true;
    } catch (const laam::RwsError& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      state_.rws_ok = false;
      fault = std::string(e.connectionLost() ? "HTTP connection lost" : "RWS request failed") + ": " + e.what();
    }
    if (!fault.empty()) break;
    // Output changes are published at once (not only at 10 Hz): they are what the cell watches.
    if (changed) publishState();
    if (std::chrono::duration<double>(now - last_feedback).count() >= feedback_period_) {
      feedback("running");
      last_feedback = now;
    }
    if (exec == "running") seen_running = true;
    if (exec == "stopped" && (seen_running || elapsed > start_grace_)) break;
  }

  if (!fault.empty()) {
    feedback("stopping");
    outcome = safeStop(fault, &out.laser_off);
  } else {
    // Stopped by itself: finished, or stopped by the controller (error, emergency stop).
    std::string error;
    try {
      for (const auto& m : rws_->eventLog(0))
        if (m.sequence > elog_before && m.msgtype == "3") {
          error = m.title + (m.description.empty() ? "" : " - " + m.description);
          break;
        }
    } catch (const std::exception& e) {
      error = std::string("event log unreadable: ") + e.what();
    }
    std::string off_error;
    out.laser_off = laserOff(&off_error);
    outcome = (error.empty() ? "program " + program + " finished" : "program " + program +
                                                                      " stopped by the controller: " + error) +
              ", laser off " + (out.laser_off ? "confirmed" : "NOT confirmed (" + off_error + ")");
    if (!error.empty()) fault = error;
    out.finished = error.empty();
  }
  // Tidy up: unload (needs mastership); a failure here does not change the outcome.
  try {
    rws_->requestMastership();
    for (const auto& m : job.modules) rws_->unloadModule(m.name);
    rws_->releaseMastership();
  } catch (const std::exception& e) {
    outcome += "; unload failed: " + std::string(e.what());
  }
  refreshStatus(false);
  return finish(outcome, !fault.empty());
}

}  // namespace laam_correction

PLUGINLIB_EXPORT_CLASS(laam_correction::RapidBridgeNodelet, nodelet::Nodelet)
