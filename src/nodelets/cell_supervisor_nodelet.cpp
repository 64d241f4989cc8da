// CellSupervisor: the paper's five-step cycle (laam::runBuild, Sec. 2.3) on the cell. Thin: the
// cycle logic, the build record and the nominal surface live in laam_core; this file turns
// each step into ROS calls on the other nodelets.
//
//   /laam/build                      actionlib laam_correction/BuildPart (server)
//   ~pause, ~resume                  std_srvs/Trigger: hold the build before its next layer / step
//   ~scan_now                        std_srvs/Trigger: one scan pass now (idle only)
//   ~plan_now                        std_srvs/Trigger: plan the last scan at the current height
//   ~execute_correction              std_srvs/Trigger: run the last planned correction (idle only)
// Uses: the bridge's ExecuteProgram action (~bridge_action), the assembler's ~start / ~stop and
// its cloud (~scan_topic), the planner's ~plan_at, and in simulation the twin's ~reset and height
// map (volume error against the nominal part). Parameters: docs/cell.md (SI units).
#include <actionlib/client/simple_action_client.h>
#include <actionlib/server/simple_action_server.h>
#include <nodelet/nodelet.h>
#include <pcl_conversions/pcl_conversions.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <pluginlib/class_list_macros.hpp>
#include <sstream>

#include "laam_correction/BuildPartAction.h"
#include "laam_correction/ExecuteProgramAction.h"
#include "laam_correction/HeightMap.h"
#include "laam_correction/PlanCorrection.h"
#include "laam_correction/ToolPath.h"
#include "laam_correction/cell/build_record.hpp"
#include "laam_correction/cell/build_runner.hpp"
#include "laam_correction/cad/part_nominal.hpp"
#include "ros_support/toolpath_conversions.hpp"
#include "laam_correction/cad/stl_shapes.hpp"
#include "laam_correction/cad/stl_slicer.hpp"

namespace laam_correction {

namespace {

// Thrown through runBuild when the operator cancels: the bridge has already stopped the robot.
struct Cancelled : std::runtime_error {
  using std::runtime_error::runtime_error;
};

laam_correction::ToolPath toMsg(const laam::ToolPath& path, const std::string& kind, int cycle, double h) {
  laam_correction::ToolPath m;
  m.header.frame_id = "workpiece";
  m.header.stamp = ros::Time::now();
  m.kind = kind;
  m.cycle = cycle;
  m.layer_height = h;
  laam_correction::toSegmentsMsg(path, m);
  return m;
}

// The plan the planner nodelet made, in the core's terms (what runBuild and the record use).
laam::CorrectionPlan fromReport(const laam_correction::DefectReport& r, const laam_correction::ToolPath& path) {
  laam::CorrectionPlan p;
  p.points_inside = r.points_inside;
  p.filter_stats.input = r.points_input;
  p.filter_stats.non_finite = r.points_non_finite;
  p.filter_stats.output = r.points_filtered;
  p.z_min = r.z_min;
  p.z_max = r.z_max;
  p.z_mean = r.z_mean;
  p.delta_h = r.delta_h;
  p.layer_height = r.layer_height;
  p.correct = r.correct;
  for (std::size_t k = 0; k < r.correction_layers; ++k) {
    laam::LayerPlan l;
    l.index = static_cast<int>(k);
    if (k < r.layer_z_ref.size()) l.z_ref = r.layer_z_ref[k];
    if (k < r.layer_region_area.size()) l.region_area = r.layer_region_area[k];
    p.layers.push_back(l);
  }
  p.toolpath = laam_correction::fromToolPathMsg(path);
  p.volume_below_top = r.volume_to_fill;
  p.volume_above_mean = r.volume_above_mean;
  p.times.filter = r.time_filter;
  p.times.slice = r.time_slice;
  p.times.dbscan = r.time_dbscan;
  p.times.hull = r.time_hull;
  p.times.region = r.time_region;
  p.times.toolpath = r.time_toolpath;
  p.times.total = r.time_total;
  p.warnings = r.warnings;
  return p;
}

std::string timestampNow() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&t));
  return buf;
}

}  // namespace

class CellSupervisorNodelet : public nodelet::Nodelet {
 public:
  ~CellSupervisorNodelet() override {
    shutdown_ = true;
    if (server_) server_->shutdown();
  }

 private:
  using BuildServer = actionlib::SimpleActionServer<laam_correction::BuildPartAction>;
  using BridgeClient = actionlib::SimpleActionClient<laam_correction::ExecuteProgramAction>;

  // The cell as runBuild sees it: every step a ROS call, every result recorded.
  class RosCell : public laam::CellBackend {
   public:
    RosCell(CellSupervisorNodelet& s, laam::BuildRecord* record) : s_(s), record_(record) {}
    void execute(const laam::ToolPath& path, const std::string& what) override {
      const bool correction = what.find("correction") != std::string::npos;
      for (const auto& seg : path.segments) top_ = std::max(top_, std::max(seg.start.z(), seg.end.z()));
      s_.runProgram(toMsg(path, correction ? "correction" : "nominal", cycle, layer_height), what, record_, cycle);
    }
    laam::Cloud::Ptr scan(int c, const std::string& what) override {
      cycle = c;
      scan_stamp_ = ros::Time();
      auto cloud = s_.scanPart(what, top_, record_, c, &scan_stamp_);
      return cloud;
    }
    laam::CorrectionPlan plan(const laam::Cloud&, const laam::PolygonWithHoles&, const laam::PlannerParams& params,
                              int c) override {
      // The part is sliced at most at its top (max_top: the build's height); n_i rounding may
      // aim a cycle up to h/2 above it.
      return s_.planScan(scan_stamp_, std::min(nominal_top, params.max_top), c, params, record_);
    }
    int cycle = 1;
    double layer_height = 0.0005;
    double nominal_top = 0.0;  // m, what the part should measure now (set by the observer)

   private:
    CellSupervisorNodelet& s_;
    laam::BuildRecord* record_;
    double top_ = 0.0;  // m, highest tool-path point so far: the scan runs above it
    ros::Time scan_stamp_;
  };

  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::string home = std::getenv("ROS_HOME") ? std::getenv("ROS_HOME")
                                               : std::string(std::getenv("HOME") ? std::getenv("HOME") : "/tmp") + "/.ros";
    pnh.param<std::string>("output_root", output_root_, home + "/laam_builds");  // folder of the build folders
    pnh.param<std::string>("bridge_action", bridge_action_, "/laam/rapid_bridge/execute");
    pnh.param<std::string>("assembler_ns", assembler_ns_, "/laam/hand_eye_assembler");
    pnh.param<std::string>("scan_topic", scan_topic_, "/laam/scan/cloud");
    pnh.param<std::string>("planner_ns", planner_ns_, "/laam/correction_planner");
    pnh.param<std::string>("twin_ns", twin_ns_, "");  // simulation: "/laam/process_twin"; real cell: ""
    pnh.param<std::string>("height_map_topic", height_map_topic_, "/laam/twin/height_map");
    pnh.param("part_unit_scale", part_unit_scale_, 0.001);  // m per STL unit of goal part files (CAD: mm)
    pnh.param("default_part_size", default_part_size_, std::vector<double>{0.030, 0.030, 0.016});  // [m, m, m]
    pnh.param("scan_height", scan_height_, 0.095);   // m, sensor origin above the part top (2950-50 mid-range)
    pnh.param("scan_margin", scan_margin_, 0.008);   // m, run-in / run-out beyond the part along a pass
    pnh.param("scan_width", scan_width_, 0.040);     // m, part width covered by one pass (fan: 50 mm at 95 mm)
    pnh.param("scan_speed", scan_speed_, 0.02);      // m/s (paper: 20 mm/s)
    pnh.param("scan_wait", scan_wait_, 10.0);        // s (wall), for the assembled cloud after a pass
    pnh.param("connect_timeout", connect_timeout_, 10.0);   // s (wall), for the bridge action server
    pnh.param("program_timeout", program_timeout_, 0.0);    // s (wall) per program, 0 = none
    pnh.param("measure_after_correction", measure_after_correction_, true);
    pnh.param("max_cycles", max_cycles_, 100);
    // Nominal layers (Table 1).
    pnh.param("hatch_spacing", nominal_.zigzag.dx, nominal_.zigzag.dx);       // m
    pnh.param("print_speed", nominal_.print_speed, nominal_.print_speed);     // m/s
    pnh.param("travel_speed", nominal_.travel_speed, nominal_.travel_speed);  // m/s
    pnh.param("min_on_length", nominal_.min_on_length, nominal_.min_on_length);  // m
    // H_a after a correction is measured with these (the planner nodelet plans with its own, live ones).
    pnh.param("voxel_size", planner_.filter.voxel_size, planner_.filter.voxel_size);  // m
    pnh.param("edge_margin", planner_.edge_margin, planner_.edge_margin);             // m
    if (default_part_size_.size() != 3 || !(default_part_size_[0] > 0 && default_part_size_[1] > 0 && default_part_size_[2] > 0))
      throw std::invalid_argument("CellSupervisor: ~default_part_size must be [sx, sy, sz] > 0 m");
    if (!(scan_width_ > 0) || !(scan_speed_ > 0) || !(scan_height_ > 0))
      throw std::invalid_argument("CellSupervisor: ~scan_width, ~scan_speed and ~scan_height must be > 0");

    start_scan_ = nh.serviceClient<std_srvs::Trigger>(assembler_ns_ + "/start");
    stop_scan_ = nh.serviceClient<std_srvs::Trigger>(assembler_ns_ + "/stop");
    plan_at_ = nh.serviceClient<laam_correction::PlanCorrection>(planner_ns_ + "/plan_at");
    if (!twin_ns_.empty()) {
      twin_reset_ = nh.serviceClient<std_srvs::Trigger>(twin_ns_ + "/reset");
      map_sub_ = nh.subscribe(height_map_topic_, 1, &CellSupervisorNodelet::onHeightMap, this);
    }
    scan_sub_ = nh.subscribe(scan_topic_, 1, &CellSupervisorNodelet::onScan, this);
    plan_sub_ = nh.subscribe("/laam/plan/toolpath", 1, &CellSupervisorNodelet::onPlannedPath, this);
    services_.push_back(pnh.advertiseService("pause", &CellSupervisorNodelet::onPause, this));
    services_.push_back(pnh.advertiseService("resume", &CellSupervisorNodelet::onResume, this));
    services_.push_back(pnh.advertiseService("scan_now", &CellSupervisorNodelet::onScanNow, this));
    services_.push_back(pnh.advertiseService("plan_now", &CellSupervisorNodelet::onPlanNow, this));
    services_.push_back(pnh.advertiseService("execute_correction", &CellSupervisorNodelet::onExecuteCorrection, this));
    server_ = std::make_unique<BuildServer>(nh, "/laam/build", [this](const laam_correction::BuildPartGoalConstPtr& g) { onBuild(g); }, false);
    server_->start();
    NODELET_INFO("CellSupervisor: /laam/build ready; builds are recorded under %s; bridge %s, twin %s", output_root_.c_str(),
                 bridge_action_.c_str(), twin_ns_.empty() ? "none (real cell)" : twin_ns_.c_str());
  }

  // ---- subscriptions ----------------------------------------------------------------------

  void onScan(const sensor_msgs::PointCloud2ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_scan_ = msg;
  }
  void onHeightMap(const laam_correction::HeightMapConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_map_ = msg;
  }
  void onPlannedPath(const laam_correction::ToolPathConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_plan_ = msg;
  }

  // ---- the steps as ROS calls -------------------------------------------------------------

  bool cancelRequested() const { return shutdown_ || (server_ && server_->isActive() && server_->isPreemptRequested()); }

  // Runs one program through the bridge and returns when it has ended. Throws Cancelled when
  // the operator cancelled (the bridge stopped the robot with the laser off), runtime_error on
  // any other failure.
  void runProgram(const laam_correction::ToolPath& path, const std::string& what, laam::BuildRecord* record, int cycle) {
    // Made on first use, not in onInit: an action client waits for valid ROS time, which in
    // simulation only starts when the bridge (loaded into the same manager) publishes /clock.
    if (!bridge_) bridge_ = std::make_unique<BridgeClient>(getNodeHandle(), bridge_action_);
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(connect_timeout_);
    while (!bridge_->isServerConnected() && !bridge_->waitForServer(ros::Duration(0.2)))
      if (ros::WallTime::now() > give_up || !ros::ok())
        throw std::runtime_error("the RAPID bridge (" + bridge_action_ + ") is not running");
    laam_correction::ExecuteProgramGoal goal;
    goal.path = path;
    bridge_->sendGoal(goal);
    const auto t0 = std::chrono::steady_clock::now();
    bool cancel_sent = false;
    auto cancel_time = t0;
    while (!bridge_->getState().isDone()) {
      if (!cancel_sent && cancelRequested()) {
        bridge_->cancelGoal();  // the bridge stops the program and switches the laser off
        cancel_sent = true;
        cancel_time = std::chrono::steady_clock::now();
      }
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!cancel_sent && program_timeout_ > 0 && elapsed > program_timeout_) {
        bridge_->cancelGoal();
        bridge_->waitForResult(ros::Duration(30.0));
        throw std::runtime_error(what + ": program ran longer than ~program_timeout; stopped");
      }
      if (cancel_sent && std::chrono::duration<double>(std::chrono::steady_clock::now() - cancel_time).count() > 60.0)
        throw Cancelled("cancelled during " + what + ", but the bridge did not confirm the stop within 60 s");
      if (!ros::ok()) throw std::runtime_error("ROS is shutting down");
      ros::WallDuration(0.02).sleep();
    }
    const auto result = bridge_->getResult();
    if (record && result) {
      for (std::size_t k = 0; k < result->module_names.size() && k < result->module_texts.size(); ++k)
        record->writeCycleFile(cycle, "rapid/" + laam::fileSafe(what) + "_" + laam::fileSafe(result->module_names[k]) + ".mod",
                               result->module_texts[k]);
    }
    const std::string message = result ? result->message : bridge_->getState().getText();
    if (cancel_sent || cancelRequested()) {
      throw Cancelled("cancelled during " + what + ": " + message +
                      (result && result->laser_off_confirmed ? "" : " (laser off NOT confirmed by the controller)"));
    }
    if (bridge_->getState() != actionlib::SimpleClientGoalState::SUCCEEDED || !result || !result->success)
      throw std::runtime_error(what + ": " + message);
  }

  // One scan: passes over the part at `top` + scan_height while the assembler collects.
  laam::Cloud::Ptr scanPart(const std::string& what, double top, laam::BuildRecord* record, int cycle, ros::Time* stamp) {
    laam::Point3 lo, hi;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      lo = part_lo_;
      hi = part_hi_;
    }
    // Passes along y (the laser line runs along x with the tool pointing down), side by side in x.
    const double width = hi.x() - lo.x();
    const int passes = std::max(1, static_cast<int>(std::ceil(width / scan_width_ - 1e-9)));
    laam::ToolPath path;
    const double z = top + scan_height_;
    for (int k = 0; k < passes; ++k) {
      const double x = lo.x() + (k + 0.5) * width / passes;
      const bool forward = k % 2 == 0;
      laam::ToolSegment s;
      s.start = laam::Point3(x, forward ? lo.y() - scan_margin_ : hi.y() + scan_margin_, z);
      s.end = laam::Point3(x, forward ? hi.y() + scan_margin_ : lo.y() - scan_margin_, z);
      s.laser_on = false;
      s.speed = scan_speed_;
      path.segments.push_back(s);
    }
    ros::Time before;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (last_scan_) before = last_scan_->header.stamp;
    }
    callTrigger(start_scan_, "start the scan");
    try {
      runProgram(toMsg(path, "scan", cycle, 0.0), "scan " + what, record, cycle);
    } catch (...) {
      std_srvs::Trigger t;
      stop_scan_.call(t);  // leave the assembler idle whatever happened
      throw;
    }
    const std::string stop_reply = callTrigger(stop_scan_, "finish the scan");
    sensor_msgs::PointCloud2ConstPtr msg;
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(scan_wait_);
    while (ros::ok()) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (last_scan_ && last_scan_->header.stamp != before) msg = last_scan_;
      }
      if (msg || ros::WallTime::now() > give_up) break;
      ros::WallDuration(0.01).sleep();
    }
    if (!msg) throw std::runtime_error("no assembled scan arrived on " + scan_topic_ + " after the pass");
    auto cloud = std::make_shared<laam::Cloud>();
    pcl::fromROSMsg(*msg, *cloud);
    if (cloud->empty()) throw std::runtime_error("the scan pass produced no point (is the scanner publishing?)");
    if (record) record->writeScan(cycle, what, *cloud);
    recordSidecar(stop_reply, record, cycle, what);
    *stamp = msg->header.stamp;
    return cloud;
  }

  // `params`: what the build runner decides per cycle (max_top, anchor_top, fill_to_nearest); the
  // rest are the planner's own live parameters.
  laam::CorrectionPlan planScan(const ros::Time& stamp, double nominal_top, int cycle, const laam::PlannerParams& params,
                                laam::BuildRecord* record) {
    const double max_top = params.max_top;
    laam_correction::PlanCorrection srv;
    srv.request.scan_stamp = stamp;
    srv.request.scan_wait = scan_wait_;
    srv.request.nominal_height = nominal_top;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      srv.request.part_file = part_path_;
    }
    srv.request.part_unit_scale = 1.0;  // the build's copy of the part is in metres
    srv.request.cycle = cycle;
    srv.request.max_top = std::isfinite(max_top) ? max_top : 0.0;
    srv.request.anchor_top = params.anchor_top;
    srv.request.fill_to_nearest = params.fill_to_nearest;
    if (!plan_at_.exists() && !plan_at_.waitForExistence(ros::Duration(connect_timeout_)))
      throw std::runtime_error("the correction planner (" + planner_ns_ + "/plan_at) is not running");
    if (!plan_at_.call(srv)) throw std::runtime_error("the call to " + planner_ns_ + "/plan_at failed");
    if (!srv.response.success) throw std::runtime_error("planning failed: " + srv.response.message);
    laam::CorrectionPlan plan = fromReport(srv.response.report, srv.response.toolpath);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_plan_delta_h_ = plan.delta_h;
    }
    if (record) {
      nlohmann::json j = {{"units", {{"length", "m"}, {"time", "s"}}},
                          {"cycle", cycle},
                          {"nominal_height_m", nominal_top},
                          {"z_min_m", plan.z_min},
                          {"z_max_m", plan.z_max},
                          {"z_mean_m", plan.z_mean},
                          {"delta_h_m", plan.delta_h},
                          {"correct", plan.correct},
                          {"correction_layers", plan.layers.size()},
                          {"time_total_s", plan.times.total},
                          {"warnings", plan.warnings}};
      nlohmann::json segs = nlohmann::json::array();
      for (const auto& s : plan.toolpath.segments)
        segs.push_back({{"start", {s.start.x(), s.start.y(), s.start.z()}},
                        {"end", {s.end.x(), s.end.y(), s.end.z()}},
                        {"laser_on", s.laser_on},
                        {"layer", s.layer},
                        {"speed", s.speed}});
      j["segments"] = segs;
      record->writeCycleFile(cycle, "plan.json", j.dump(1) + "\n");
    }
    return plan;
  }

  // Returns the service's message.
  std::string callTrigger(ros::ServiceClient& client, const std::string& what) {
    if (!client.exists() && !client.waitForExistence(ros::Duration(connect_timeout_)))
      throw std::runtime_error("cannot " + what + ": " + client.getService() + " is not available");
    std_srvs::Trigger t;
    if (!client.call(t)) throw std::runtime_error("cannot " + what + ": the call to " + client.getService() + " failed");
    if (!t.response.success) throw std::runtime_error("cannot " + what + ": " + t.response.message);
    return t.response.message;
  }

  // The assembler's sidecar (named in its stop reply) copied into the build folder; a missing
  // sidecar is reported, not fatal: the cloud itself is recorded either way.
  void recordSidecar(const std::string& stop_reply, laam::BuildRecord* record, int cycle, const std::string& what) {
    if (!record) return;
    try {
      const auto j = nlohmann::json::parse(stop_reply.substr(stop_reply.find('{')));
      const std::string path = j.value("json", std::string());
      std::ifstream in(path);
      if (path.empty() || !in) throw std::runtime_error("no sidecar file '" + path + "'");
      std::stringstream text;
      text << in.rdbuf();
      record->writeScanSidecar(cycle, what, text.str());
    } catch (const std::exception& e) {
      NODELET_WARN("CellSupervisor: the scan's sidecar is not in the build folder: %s", e.what());
    }
  }

  // Integrated absolute volume error of the twin's surface against the nominal part so far
  // (simulation only; nothing on a real cell).
  std::optional<double> volumeError(double height) {
    laam_correction::HeightMapConstPtr map;
    std::shared_ptr<laam::PartMesh> part;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      map = last_map_;
      part = part_;
    }
    if (twin_ns_.empty() || !map || !part || map->data.size() != std::size_t(map->width) * map->height) return std::nullopt;
    laam::HeightGrid g;
    g.resolution = map->resolution;
    g.width = static_cast<int>(map->width);
    g.height = static_cast<int>(map->height);
    g.origin_x = map->origin.x;
    g.origin_y = map->origin.y;
    g.z = map->data;
    // The nominal part up to the height it should have now (all of it at the end).
    const double h = layer_height_;
    const laam::NominalSurface full = laam::nominalTopSurface(*part, h, 0.0);
    const double cap = height;
    return laam::absoluteVolumeError(g, [&](double x, double y) { return std::min(full(x, y), cap); });
  }

  // ---- the build action -------------------------------------------------------------------

  void onBuild(const laam_correction::BuildPartGoalConstPtr& goal) {
    laam_correction::BuildPartResult result;
    auto abort = [&](const std::string& why) {
      result.success = false;
      result.message = why;
      NODELET_ERROR("build: %s", why.c_str());
      server_->setAborted(result, why);
    };
    if (busy_.exchange(true)) return abort("another operation is running");
    struct Idle {
      std::atomic<bool>& b;
      ~Idle() { b = false; }
    } idle{busy_};
    paused_ = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_plan_delta_h_ = 0.0;  // nothing measured in this build yet
    }

    // Goal -> spec. Zeros take the cell's defaults (Table 1, the paper's block).
    const double h = goal->layer_height > 0 ? goal->layer_height : 0.0005;
    const double hn = goal->cycle_height > 0 ? goal->cycle_height : 8 * h;
    if (!(h <= 0.005) || hn < h - 1e-12) return abort("need 0 < layer_height <= 0.005 m and cycle_height >= layer_height");
    std::shared_ptr<laam::PartMesh> part;
    laam::TriangleSoup soup;
    try {
      soup = goal->part_file.empty() ? laam::boxMesh(default_part_size_[0], default_part_size_[1], default_part_size_[2])
                                     : laam::readStl(goal->part_file, part_unit_scale_);
      part = std::make_shared<laam::PartMesh>(soup);
    } catch (const std::exception& e) {
      return abort(std::string("cannot use the part: ") + e.what());
    }
    const double part_height = part->max().z() - part->min().z();
    const double total = goal->total_height > 0 ? goal->total_height : part_height;
    if (std::abs(part->min().z()) > 1e-6)
      return abort("the part's bottom must be at z = 0 (the substrate top, workpiece frame); it is at " +
                   std::to_string(part->min().z()) + " m");
    if (total > part_height + 1e-9) return abort("total_height exceeds the part's height");

    // Build strategy (docs/cell.md, config/strategy_tuned.yaml): read into the spec at every
    // goal, so a `rosparam load` between builds takes effect. Defaults: the paper's method.
    laam::BuildSpec spec;
    spec.nominal = nominal_;
    {
      ros::NodeHandle& pnh = getPrivateNodeHandle();
      pnh.param("hatch_angles", spec.nominal.hatch_angles_rad, nominal_.hatch_angles_rad);  // rad, cycled over layers
      pnh.param("nominal_edge_inset", spec.nominal.edge_inset, 0.0);      // m
      pnh.param("nominal_track_stride", spec.nominal.track_stride, 1);    // count
      pnh.param("correction_rounds", spec.correction_rounds, 1);          // count per cycle
      pnh.param("final_fill_to_top", spec.final_fill_to_top, false);
      pnh.param("final_peaks_below_top", spec.final_peaks_below_top, false);
      if (spec.nominal.hatch_angles_rad.empty() || spec.nominal.track_stride < 1 || spec.correction_rounds < 1 ||
          !(spec.nominal.edge_inset >= 0.0 && spec.nominal.edge_inset < 0.005))
        return abort("bad build strategy parameters: hatch_angles empty, nominal_track_stride or correction_rounds < 1, "
                     "or nominal_edge_inset outside [0, 0.005) m");
    }

    laam::BuildInfo info;
    info.label = std::string(goal->correction ? "corrected" : "open_loop");
    info.strategy = {{"hatch_angles_rad", spec.nominal.hatch_angles_rad},
                     {"nominal_edge_inset_m", spec.nominal.edge_inset},
                     {"nominal_track_stride", spec.nominal.track_stride},
                     {"correction_rounds", spec.correction_rounds},
                     {"final_fill_to_top", spec.final_fill_to_top},
                     {"final_peaks_below_top", spec.final_peaks_below_top}};
    {
      // The planner's strategy parameters as they are now (live-tunable there).
      ros::NodeHandle planner(planner_ns_);
      double region_inset = 0.0, end_trim = 0.0;
      int track_stride = 1;
      bool alternate_hatch = false;
      planner.param("region_inset", region_inset, 0.0);
      planner.param("end_trim", end_trim, 0.0);
      planner.param("track_stride", track_stride, 1);
      planner.param("alternate_hatch", alternate_hatch, false);
      info.strategy["planner"] = {{"region_inset_m", region_inset},
                                  {"end_trim_m", end_trim},
                                  {"track_stride", track_stride},
                                  {"alternate_hatch", alternate_hatch}};
    }
    info.part_file = goal->part_file;
    info.layer_height = h;
    info.cycle_height = hn;
    info.total_height = total;
    info.correction = goal->correction;
    info.seed = goal->seed;
    std::unique_ptr<laam::BuildRecord> record;
    try {
      record = std::make_unique<laam::BuildRecord>(output_root_, info, timestampNow());
      // The build's own copy of the part, in metres: what the planner slices.
      laam::writeStl(record->dir() + "/part.stl", soup, laam::StlFormat::Binary);
    } catch (const std::exception& e) {
      return abort(std::string("cannot create the build folder: ") + e.what());
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      part_ = part;
      part_path_ = record->dir() + "/part.stl";
      part_lo_ = part->min();
      part_hi_ = part->max();
      layer_height_ = h;
    }
    result.output_dir = record->dir();

    // Simulation: a fresh substrate with the goal's powder-flow seed.
    if (!twin_ns_.empty()) {
      ros::param::set(twin_ns_ + "/seed", static_cast<int>(goal->seed));
      try {
        callTrigger(twin_reset_, "reset the deposition twin");
      } catch (const std::exception& e) {
        return abort(e.what());
      }
    }

    // The section just below z: at the part's top (the last scan) it is the top face's outline.
    spec.section_at = [part](double z) {
      laam::SliceOptions o;
      o.side = laam::SliceSide::Below;
      return part->slice(z, o);
    };
    spec.layer_height = h;
    spec.cycle_height = hn;
    spec.total_height = total;
    spec.correction = goal->correction;
    spec.measure_after_correction = measure_after_correction_;
    spec.planner = planner_;
    spec.nominal.layer_height = h;
    spec.max_cycles = max_cycles_;

    RosCell cell(*this, record.get());
    cell.layer_height = h;
    const int per_cycle = static_cast<int>(std::lround(hn / h));
    const int total_layers = static_cast<int>(std::lround(total / h));
    laam_correction::BuildPartFeedback fb;
    fb.target_height = total;
    fb.cycles = static_cast<int>(std::ceil(total_layers / double(per_cycle)));
    int layers_before = 0;  // nominal layers of the finished cycles
    int cycle_layers = 0;   // n_i of the running cycle
    double height = 0.0;    // m, the runner's height: measured (closed loop) or nominal (open loop)
    laam::BuildObserver obs;
    obs.on_step = [&](laam::BuildStep step, int c, int j, int n) {
      fb.step = laam::buildStepName(step);
      fb.cycle = c;
      fb.layer = j;
      fb.layers = n;
      cell.cycle = c;
      if (step == laam::BuildStep::Deposit) cycle_layers = n;
      if (step == laam::BuildStep::Scan) cell.nominal_top = height + cycle_layers * h;
      if (step == laam::BuildStep::Correct || step == laam::BuildStep::Update) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (last_plan_delta_h_ > 0) fb.delta_h = last_plan_delta_h_;  // this cycle's plan, before its record
      }
      int done = layers_before + (step == laam::BuildStep::Deposit ? j - 1 : cycle_layers);
      if (step == laam::BuildStep::Done) done = total_layers;
      fb.progress = std::min(1.0, done / double(std::max(1, total_layers)));
      server_->publishFeedback(fb);
    };
    laam::BuildOutcome so_far;
    obs.on_cycle = [&](const laam::CycleRecord& rec) {
      height = spec.correction ? rec.height_after : cell.nominal_top;
      layers_before += rec.nominal_layers;
      so_far.cycles.push_back(rec);
      const auto ve = volumeError(std::min(rec.cycle * hn, total));  // the nominal part up to this cycle's height
      try {
        record->writeCycle(rec, cell.nominal_top, ve);
      } catch (const std::exception& e) {
        NODELET_ERROR("build record: %s", e.what());
      }
      fb.delta_h = rec.delta_h;
      fb.height = rec.height_after;
      fb.volume_error = ve.value_or(0.0);
      if (rec.corrected) fb.cycles = std::max(fb.cycles, rec.cycle + 1);
      if (rec.next_layers > 0) fb.cycles = std::max(fb.cycles, rec.cycle + 1);
      server_->publishFeedback(fb);
      NODELET_INFO("cycle %d: %d layers, dh %.3f mm, %d correction layers, H_a %.3f mm, next %d", rec.cycle,
                   rec.nominal_layers, rec.delta_h * 1e3, rec.correction_layers, rec.height_after * 1e3, rec.next_layers);
    };
    obs.cancelled = [&] {
      while ((paused_ || manual_running_) && !cancelRequested() && ros::ok()) ros::WallDuration(0.05).sleep();
      return cancelRequested() || !ros::ok();
    };

    const nlohmann::json section = {
        {"centre_m", {0.5 * (part_lo_.x() + part_hi_.x()), 0.5 * (part_lo_.y() + part_hi_.y())}},
        {"size_m", {part_hi_.x() - part_lo_.x(), part_hi_.y() - part_lo_.y()}}};
    laam::BuildOutcome outcome;
    std::string failure;
    bool cancelled = false;
    try {
      outcome = laam::runBuild(spec, cell, obs);
      cancelled = outcome.cancelled;
    } catch (const Cancelled& e) {
      cancelled = true;
      failure = e.what();
    } catch (const std::exception& e) {
      failure = e.what();
    }
    if (!failure.empty() || cancelled) {
      // Make sure nothing is left running with the beam on, whatever failed.
      if (bridge_ && bridge_->isServerConnected() && !bridge_->getState().isDone()) {
        bridge_->cancelGoal();
        bridge_->waitForResult(ros::Duration(30.0));
      }
      outcome.cycles = so_far.cycles;
      for (const auto& c : so_far.cycles) {
        outcome.nominal_layers += c.nominal_layers;
        outcome.correction_layers += c.correction_layers;
        outcome.final_height = c.height_after;
      }
      outcome.cancelled = cancelled;
    }
    const auto ve = volumeError(total);
    result.final_height = outcome.final_height;
    result.height_error = total - outcome.final_height;
    result.volume_error = ve.value_or(0.0);
    result.correction_layers = outcome.correction_layers;
    result.success = failure.empty() && !cancelled;
    result.message = cancelled ? (failure.empty() ? "cancelled" : failure)
                               : (failure.empty() ? "built to " + std::to_string(outcome.final_height * 1e3) + " mm" : failure);
    try {
      record->writeSummary(result.success, result.message, outcome, total, ve, section);
    } catch (const std::exception& e) {
      NODELET_ERROR("build record: %s", e.what());
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_top_ = outcome.final_height;
    }
    NODELET_INFO("build %s: %s (%s)", result.success ? "done" : "ended", result.message.c_str(), record->dir().c_str());
    if (cancelled)
      server_->setPreempted(result, result.message);
    else if (result.success)
      server_->setSucceeded(result, result.message);
    else
      server_->setAborted(result, result.message);
  }

  // ---- operator services ------------------------------------------------------------------

  bool onPause(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    res.success = server_->isActive();
    if (res.success) paused_ = true;
    res.message = res.success ? "paused: the build holds before its next layer or step (the running layer finishes)"
                              : "no build is running";
    return true;
  }
  bool onResume(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    res.success = paused_.exchange(false);
    res.message = res.success ? "resumed" : "the build was not paused";
    return true;
  }

  // Manual operations share the robot with builds: one at a time, never during a build.
  template <typename F>
  bool manual(std_srvs::Trigger::Response& res, const std::string& what, F f) {
    // Idle, or a paused build (its thread waits in obs.cancelled, which also waits for this).
    const bool during_pause = paused_ && server_->isActive();
    if (during_pause) {
      if (manual_running_.exchange(true)) {
        res.success = false;
        res.message = "cannot " + what + ": another manual step is running";
        return true;
      }
      if (!paused_) {  // resumed meanwhile
        manual_running_ = false;
        res.success = false;
        res.message = "cannot " + what + ": the build was resumed";
        return true;
      }
    } else if (busy_.exchange(true)) {
      res.success = false;
      res.message = "cannot " + what + ": a build is running (pause it first) or another operation is";
      return true;
    }
    try {
      res.message = f();
      res.success = true;
    } catch (const std::exception& e) {
      res.success = false;
      res.message = "cannot " + what + ": " + e.what();
    }
    if (during_pause)
      manual_running_ = false;
    else
      busy_ = false;
    return true;
  }

  bool onScanNow(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    return manual(res, "scan", [&] {
      ros::Time stamp;
      double top;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        top = last_top_;
      }
      auto cloud = scanPart("manual", top, nullptr, 0, &stamp);
      return "scanned " + std::to_string(cloud->size()) + " points";
    });
  }
  bool onPlanNow(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    return manual(res, "plan", [&] {
      double top;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        top = last_top_;
      }
      auto plan = planScan(ros::Time(), top, 0, laam::PlannerParams{}, nullptr);  // no top limit
      std::ostringstream m;
      m << "planned: dh " << plan.delta_h * 1e3 << " mm, " << plan.layers.size() << " correction layers";
      return m.str();
    });
  }
  bool onExecuteCorrection(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    return manual(res, "execute the correction", [&] {
      laam_correction::ToolPathConstPtr path;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        path = last_plan_;
      }
      if (!path || path->segments.empty()) throw std::runtime_error("there is no planned correction");
      runProgram(*path, "manual correction", nullptr, 0);
      return std::string("correction executed");
    });
  }

  // Parameters (docs/cell.md).
  std::string output_root_, bridge_action_, assembler_ns_, scan_topic_, planner_ns_, twin_ns_, height_map_topic_;
  double part_unit_scale_ = 0.001;
  std::vector<double> default_part_size_;
  double scan_height_ = 0.095, scan_margin_ = 0.008, scan_width_ = 0.04, scan_speed_ = 0.02, scan_wait_ = 10.0;
  double connect_timeout_ = 10.0, program_timeout_ = 0.0;
  bool measure_after_correction_ = true;
  int max_cycles_ = 100;
  laam::NominalPathParams nominal_;
  laam::PlannerParams planner_;

  std::unique_ptr<BuildServer> server_;
  std::unique_ptr<BridgeClient> bridge_;
  ros::ServiceClient start_scan_, stop_scan_, plan_at_, twin_reset_;
  ros::Subscriber scan_sub_, map_sub_, plan_sub_;
  std::vector<ros::ServiceServer> services_;
  std::atomic<bool> busy_{false}, paused_{false}, shutdown_{false};
  std::atomic<bool> manual_running_{false};  // a manual step runs while the build is paused
  double last_plan_delta_h_ = 0.0;           // m, the last plan's delta h (feedback), under mutex_

  std::mutex mutex_;  // guards what follows
  sensor_msgs::PointCloud2ConstPtr last_scan_;
  laam_correction::HeightMapConstPtr last_map_;
  laam_correction::ToolPathConstPtr last_plan_;
  std::shared_ptr<laam::PartMesh> part_;
  std::string part_path_;
  laam::Point3 part_lo_{-0.015, -0.015, 0.0}, part_hi_{0.015, 0.015, 0.016};
  double layer_height_ = 0.0005;
  double last_top_ = 0.0;  // m, the part's top as last built (manual scans run above it)
};

}  // namespace laam_correction

PLUGINLIB_EXPORT_CLASS(laam_correction::CellSupervisorNodelet, nodelet::Nodelet)
