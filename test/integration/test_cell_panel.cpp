// The CellPanel against a scripted supervisor (action server + Trigger services) in the same
// process, without RViz: a Qt offscreen application drives the panel's widgets by object name.
// Needs a ROS master (rostest test/integration/cell_panel.test).
#include "cell_panel.hpp"

#include <actionlib/client/simple_action_client.h>
#include <actionlib/server/simple_action_server.h>
#include <dynamic_reconfigure/ConfigDescription.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rviz/config.h>
#include <std_srvs/Trigger.h>

#include <QApplication>
#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

using laam_correction::BuildPartAction;
using laam_correction::CellPanel;

namespace {

// Runs the Qt event loop until pred() holds or timeout_s passes.
bool waitFor(const std::function<bool()>& pred, double timeout_s = 10.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

template <class T>
T* child(QWidget* w, const char* name) {
  T* c = w->findChild<T*>(name);
  if (!c) ADD_FAILURE() << "no widget " << name;
  return c;
}

QString logText(QWidget* panel) { return child<QPlainTextEdit>(panel, "log")->toPlainText(); }

// A supervisor stand-in: /laam/build and /laam/supervisor/* on its own callback queue.
class FakeSupervisor {
 public:
  using Server = actionlib::SimpleActionServer<BuildPartAction>;

  FakeSupervisor() {
    nh_.setCallbackQueue(&queue_);
    spinner_ = std::make_unique<ros::AsyncSpinner>(2, &queue_);
    spinner_->start();
  }
  ~FakeSupervisor() {
    stopAction();
    services_.clear();
    spinner_->stop();
  }

  void startAction() {
    finish_ = false;
    server_ = std::make_unique<Server>(
        nh_, "/laam/build", [this](const laam_correction::BuildPartGoalConstPtr& g) { execute(g); }, false);
    server_->start();
  }
  void stopAction() {
    finish_ = true;
    server_.reset();
  }

  // slow_scan: ~scan_now runs until ~cancel_manual is called (a long manual step).
  void advertiseServices(bool slow_scan = false) {
    for (const char* s : {"pause", "resume", "scan_now", "plan_now", "execute_correction", "cancel_manual"}) {
      const std::string name = s;
      services_.push_back(nh_.advertiseService<std_srvs::TriggerRequest, std_srvs::TriggerResponse>(
          std::string("/laam/supervisor/") + name,
          [this, name, slow_scan](std_srvs::TriggerRequest&, std_srvs::TriggerResponse& res) {
            if (name == "cancel_manual") manual_cancel_ = true;
            if (name == "scan_now" && slow_scan) {
              {
                std::lock_guard<std::mutex> lock(mutex_);
                calls_.push_back(name);
              }
              const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
              while (!manual_cancel_ && std::chrono::steady_clock::now() < end)
                std::this_thread::sleep_for(std::chrono::milliseconds(10));
              res.success = false;
              res.message = manual_cancel_ ? "cancelled during scan: stopped with the laser off" : "not cancelled";
              return true;
            }
            std::lock_guard<std::mutex> lock(mutex_);
            calls_.push_back(name);
            res.success = name != "plan_now";  // refuse one, to see the refusal reported
            res.message = res.success ? "ok" : "no scan yet";
            return true;
          }));
    }
  }

  bool called(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::find(calls_.begin(), calls_.end(), name) != calls_.end();
  }
  bool hasGoal() {
    std::lock_guard<std::mutex> lock(mutex_);
    return has_goal_;
  }
  laam_correction::BuildPartGoal goal() {
    std::lock_guard<std::mutex> lock(mutex_);
    return goal_;
  }
  void clearGoal() {
    std::lock_guard<std::mutex> lock(mutex_);
    has_goal_ = false;
  }
  std::atomic<bool> finish_{false};
  std::atomic<bool> preempted_{false};
  std::atomic<bool> manual_cancel_{false};

 private:
  void execute(const laam_correction::BuildPartGoalConstPtr& g) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      goal_ = *g;
      has_goal_ = true;
    }
    laam_correction::BuildPartFeedback fb;
    fb.step = "scan";
    fb.cycle = 1;
    fb.cycles = 2;
    fb.layer = 8;
    fb.layers = 8;
    fb.delta_h = 0.0007;
    fb.height = 0.004;
    fb.target_height = 0.008;
    fb.volume_error = 12.5e-9;
    fb.progress = 0.5;
    laam_correction::BuildPartResult res;
    while (ros::ok()) {
      if (server_->isPreemptRequested()) {
        preempted_ = true;
        res.message = "stopped with the laser off";
        server_->setPreempted(res);
        return;
      }
      if (finish_) {
        res.success = true;
        res.final_height = 0.008;
        res.message = "done";
        server_->setSucceeded(res);
        return;
      }
      server_->publishFeedback(fb);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  ros::NodeHandle nh_;
  ros::CallbackQueue queue_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  std::unique_ptr<Server> server_;
  std::vector<ros::ServiceServer> services_;
  std::mutex mutex_;
  std::vector<std::string> calls_;
  laam_correction::BuildPartGoal goal_;
  bool has_goal_ = false;
};

bool enabled(QWidget* panel, const char* name) { return child<QWidget>(panel, name)->isEnabled(); }

}  // namespace

TEST(CellPanel, GreysOutWithoutSupervisor) {
  auto panel = std::make_unique<CellPanel>();
  ASSERT_TRUE(waitFor([&] { return logText(panel.get()).contains("the supervisor is not running"); }));
  waitFor([] { return false; }, 1.5);  // give the service poller a round
  for (const char* b : {"start", "pause", "resume", "cancel", "scan_now", "plan_now", "execute_correction",
                        "apply_parameters", "param_voxel_size"})
    EXPECT_FALSE(enabled(panel.get(), b)) << b;
  EXPECT_TRUE(enabled(panel.get(), "layer_height"));
  EXPECT_EQ(child<QLabel>(panel.get(), "supervisor")->text(), "not running");
}

TEST(CellPanel, SendsGoalInMetresShowsFeedbackAndCancels) {
  FakeSupervisor sup;
  sup.startAction();
  auto panel = std::make_unique<CellPanel>();
  QWidget* p = panel.get();
  ASSERT_TRUE(waitFor([&] { return enabled(p, "start"); })) << logText(p).toStdString();
  child<QLineEdit>(p, "part_file")->setText("/parts/block.stl");
  child<QDoubleSpinBox>(p, "layer_height")->setValue(0.5);  // mm
  child<QDoubleSpinBox>(p, "cycle_height")->setValue(4.0);
  child<QDoubleSpinBox>(p, "total_height")->setValue(16.0);
  child<QCheckBox>(p, "correction")->setChecked(false);
  child<QSpinBox>(p, "seed")->setValue(7);
  child<QPushButton>(p, "start")->click();

  ASSERT_TRUE(waitFor([&] { return sup.hasGoal(); }));
  const auto g = sup.goal();
  EXPECT_EQ(g.part_file, "/parts/block.stl");
  EXPECT_NEAR(g.layer_height, 0.0005, 1e-12);  // metres on the wire
  EXPECT_NEAR(g.cycle_height, 0.004, 1e-12);
  EXPECT_NEAR(g.total_height, 0.016, 1e-12);
  EXPECT_FALSE(g.correction);
  EXPECT_EQ(g.seed, 7u);

  ASSERT_TRUE(waitFor([&] { return child<QLabel>(p, "cycle")->text() == "1 / 2"; }));
  EXPECT_EQ(child<QLabel>(p, "layer")->text(), "8 / 8");
  EXPECT_EQ(child<QProgressBar>(p, "progress")->value(), 500);
  EXPECT_TRUE(child<QLabel>(p, "delta_h")->text().contains("0.700 mm"))
      << child<QLabel>(p, "delta_h")->text().toStdString();
  EXPECT_TRUE(child<QLabel>(p, "delta_h")->text().contains("0.500 mm"));
  EXPECT_TRUE(child<QLabel>(p, "height")->text().startsWith("4.00 mm / 8.00 mm"));
  EXPECT_TRUE(child<QLabel>(p, "volume_error")->text().contains("12.5 mm"));
  EXPECT_FALSE(enabled(p, "start"));
  EXPECT_FALSE(enabled(p, "layer_height"));  // the running goal's settings are frozen
  EXPECT_TRUE(enabled(p, "cancel"));

  child<QPushButton>(p, "cancel")->click();
  ASSERT_TRUE(waitFor([&] { return logText(p).contains("build cancelled"); })) << logText(p).toStdString();
  EXPECT_TRUE(sup.preempted_);
  EXPECT_TRUE(logText(p).contains("stopped with the laser off"));
  EXPECT_TRUE(waitFor([&] { return enabled(p, "start") && !enabled(p, "cancel"); }));
  panel.reset();
}

TEST(CellPanel, FollowsAndCancelsABuildStartedElsewhere) {
  // A build sent by another client (laam_build): the panel shows its progress, disables Start
  // and cancels it through the action's cancel topic.
  FakeSupervisor sup;
  sup.startAction();
  auto panel = std::make_unique<CellPanel>();
  QWidget* p = panel.get();
  ASSERT_TRUE(waitFor([&] { return enabled(p, "start"); })) << logText(p).toStdString();
  ros::NodeHandle nh;
  actionlib::SimpleActionClient<laam_correction::BuildPartAction> other(nh, "/laam/build", true);
  ASSERT_TRUE(other.waitForServer(ros::Duration(10.0)));
  laam_correction::BuildPartGoal g;
  g.layer_height = 0.0005;
  other.sendGoal(g);
  ASSERT_TRUE(waitFor([&] { return logText(p).contains("started elsewhere"); })) << logText(p).toStdString();
  ASSERT_TRUE(waitFor([&] { return child<QLabel>(p, "cycle")->text() == "1 / 2"; }));
  EXPECT_TRUE(child<QLabel>(p, "height")->text().startsWith("4.00 mm / 8.00 mm"));
  EXPECT_FALSE(enabled(p, "start"));
  EXPECT_TRUE(enabled(p, "cancel"));
  child<QPushButton>(p, "cancel")->click();
  ASSERT_TRUE(waitFor([&] { return sup.preempted_.load(); })) << logText(p).toStdString();
  ASSERT_TRUE(waitFor([&] { return logText(p).contains("has ended"); })) << logText(p).toStdString();
  EXPECT_TRUE(waitFor([&] { return enabled(p, "start") && !enabled(p, "cancel"); }));
  panel.reset();
}

TEST(CellPanel, CallsSupervisorServicesAndReportsRefusals) {
  FakeSupervisor sup;
  sup.startAction();
  sup.advertiseServices();
  auto panel = std::make_unique<CellPanel>();
  QWidget* p = panel.get();
  ASSERT_TRUE(waitFor([&] { return enabled(p, "start") && enabled(p, "scan_now"); })) << logText(p).toStdString();
  EXPECT_FALSE(enabled(p, "pause"));               // nothing to pause
  EXPECT_FALSE(enabled(p, "execute_correction"));  // no plan waiting
  child<QPushButton>(p, "start")->click();
  ASSERT_TRUE(waitFor([&] { return enabled(p, "pause"); }));
  EXPECT_FALSE(enabled(p, "scan_now"));  // the cycle scans by itself while it runs
  child<QPushButton>(p, "pause")->click();
  ASSERT_TRUE(waitFor([&] { return sup.called("pause") && enabled(p, "resume") && !enabled(p, "pause"); }));
  EXPECT_TRUE(enabled(p, "scan_now"));  // paused: manual steps allowed
  child<QPushButton>(p, "plan_now")->click();
  ASSERT_TRUE(waitFor([&] { return logText(p).contains("plan correction refused: no scan yet"); }))
      << logText(p).toStdString();
  child<QPushButton>(p, "resume")->click();
  ASSERT_TRUE(waitFor([&] { return sup.called("resume") && enabled(p, "pause"); }));
  sup.finish_ = true;
  ASSERT_TRUE(waitFor([&] { return logText(p).contains("build finished"); })) << logText(p).toStdString();
  EXPECT_EQ(child<QProgressBar>(p, "progress")->value(), 1000);
  ASSERT_TRUE(waitFor([&] { return enabled(p, "scan_now"); }));
  child<QPushButton>(p, "scan_now")->click();
  EXPECT_TRUE(waitFor([&] { return sup.called("scan_now") && logText(p).contains("scan now done"); }));
  panel.reset();
}

TEST(CellPanel, CancelsAManualStep) {
  // A manual scan (or correction) runs outside any build: Cancel stops it through ~cancel_manual.
  FakeSupervisor sup;
  sup.startAction();
  sup.advertiseServices(/*slow_scan=*/true);
  auto panel = std::make_unique<CellPanel>();
  QWidget* p = panel.get();
  ASSERT_TRUE(waitFor([&] { return enabled(p, "scan_now"); })) << logText(p).toStdString();
  EXPECT_FALSE(enabled(p, "cancel"));  // nothing runs
  child<QPushButton>(p, "scan_now")->click();
  ASSERT_TRUE(waitFor([&] { return sup.called("scan_now") && enabled(p, "cancel"); })) << logText(p).toStdString();
  child<QPushButton>(p, "cancel")->click();
  ASSERT_TRUE(waitFor([&] { return logText(p).contains("scan now refused: cancelled during scan"); }))
      << logText(p).toStdString();
  EXPECT_TRUE(sup.called("cancel_manual"));
  EXPECT_TRUE(waitFor([&] { return !enabled(p, "cancel") && enabled(p, "scan_now"); }));
  panel.reset();
}

TEST(CellPanel, SurvivesSupervisorRestart) {
  FakeSupervisor sup;
  sup.startAction();
  auto panel = std::make_unique<CellPanel>();
  QWidget* p = panel.get();
  ASSERT_TRUE(waitFor([&] { return enabled(p, "start"); }));
  sup.stopAction();
  ASSERT_TRUE(waitFor([&] { return !enabled(p, "start"); })) << logText(p).toStdString();
  EXPECT_TRUE(logText(p).contains("the supervisor stopped"));
  sup.startAction();
  ASSERT_TRUE(waitFor([&] { return enabled(p, "start"); }, 15.0)) << logText(p).toStdString();
  EXPECT_TRUE(logText(p).contains("the supervisor is back"));
  sup.clearGoal();
  child<QPushButton>(p, "start")->click();
  EXPECT_TRUE(waitFor([&] { return sup.hasGoal(); }));
  sup.finish_ = true;
  EXPECT_TRUE(waitFor([&] { return logText(p).contains("build finished"); }));
  panel.reset();
}

// The planner's dynamic_reconfigure interface as dynamic_reconfigure::Server provides it:
// latched description and updates, and set_parameters. Declares all but zigzag_nl.
TEST(CellPanel, TunesPlannerThroughDynamicReconfigure) {
  ros::NodeHandle nh;
  ros::CallbackQueue queue;
  nh.setCallbackQueue(&queue);
  ros::AsyncSpinner spinner(1, &queue);
  spinner.start();
  auto auto_panel = std::make_unique<CellPanel>();
  QWidget* p = auto_panel.get();
  ASSERT_TRUE(waitFor([&] { return logText(p).contains("the correction planner is not running"); }));
  EXPECT_FALSE(enabled(p, "param_voxel_size"));

  dynamic_reconfigure::ConfigDescription description;
  dynamic_reconfigure::Group group;
  dynamic_reconfigure::Config current;
  for (const char* name : {"voxel_size", "dbscan_eps", "hull_delta", "zigzag_dx", "zigzag_dy"}) {
    dynamic_reconfigure::ParamDescription d;
    d.name = name;
    d.type = "double";
    group.parameters.push_back(d);
    dynamic_reconfigure::DoubleParameter lo, hi, v;
    lo.name = hi.name = v.name = name;
    lo.value = 0.0;
    hi.value = 0.01;
    v.value = 0.002;
    description.min.doubles.push_back(lo);
    description.max.doubles.push_back(hi);
    current.doubles.push_back(v);
  }
  dynamic_reconfigure::ParamDescription d;
  d.name = "dbscan_min_pts";
  d.type = "int";
  group.parameters.push_back(d);
  dynamic_reconfigure::IntParameter min_pts;
  min_pts.name = "dbscan_min_pts";
  min_pts.value = 12;
  current.ints.push_back(min_pts);
  description.groups.push_back(group);

  std::mutex mutex;
  dynamic_reconfigure::Config received;
  bool got = false;
  auto desc_pub =
      nh.advertise<dynamic_reconfigure::ConfigDescription>("/laam/correction_planner/parameter_descriptions", 1, true);
  auto update_pub = nh.advertise<dynamic_reconfigure::Config>("/laam/correction_planner/parameter_updates", 1, true);
  desc_pub.publish(description);
  update_pub.publish(current);
  auto srv = nh.advertiseService<dynamic_reconfigure::ReconfigureRequest, dynamic_reconfigure::ReconfigureResponse>(
      "/laam/correction_planner/set_parameters",
      [&](dynamic_reconfigure::ReconfigureRequest& req, dynamic_reconfigure::ReconfigureResponse& res) {
        std::lock_guard<std::mutex> lock(mutex);
        received = req.config;
        got = true;
        res.config = req.config;
        return true;
      });

  ASSERT_TRUE(waitFor([&] { return enabled(p, "param_voxel_size"); })) << logText(p).toStdString();
  auto* voxel = child<QDoubleSpinBox>(p, "param_voxel_size");
  EXPECT_NEAR(voxel->value(), 2.0, 1e-9);     // 0.002 m shown in mm
  EXPECT_NEAR(voxel->maximum(), 10.0, 1e-9);  // the server's limits, in mm
  EXPECT_NEAR(child<QDoubleSpinBox>(p, "param_dbscan_min_pts")->value(), 12, 1e-9);
  EXPECT_FALSE(enabled(p, "param_zigzag_nl"));  // not declared by this planner
  EXPECT_TRUE(logText(p).contains("zigzag_nl"));
  EXPECT_FALSE(enabled(p, "apply_parameters"));  // nothing edited yet

  voxel->setValue(0.5);
  ASSERT_TRUE(enabled(p, "apply_parameters"));
  child<QPushButton>(p, "apply_parameters")->click();
  ASSERT_TRUE(waitFor([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return got;
  }));
  {
    std::lock_guard<std::mutex> lock(mutex);
    bool found = false;
    for (const auto& v : received.doubles)
      if (v.name == "voxel_size") {
        found = true;
        EXPECT_NEAR(v.value, 0.0005, 1e-12);  // metres on the wire
      }
    EXPECT_TRUE(found);
    for (const auto& v : received.ints) EXPECT_NE(v.name, "zigzag_nl");
  }
  EXPECT_TRUE(waitFor([&] { return logText(p).contains("the planner took the parameters"); }));
  EXPECT_TRUE(waitFor([&] { return !enabled(p, "apply_parameters"); }));
  auto_panel.reset();
  spinner.stop();
}

TEST(CellPanel, SavesAndRestoresSettings) {
  auto a = std::make_unique<CellPanel>();
  child<QLineEdit>(a.get(), "part_file")->setText("/parts/l_shape.stl");
  child<QDoubleSpinBox>(a.get(), "layer_height")->setValue(0.4);
  child<QDoubleSpinBox>(a.get(), "cycle_height")->setValue(3.2);
  child<QDoubleSpinBox>(a.get(), "total_height")->setValue(12.0);
  child<QCheckBox>(a.get(), "correction")->setChecked(false);
  child<QSpinBox>(a.get(), "seed")->setValue(42);
  child<QDoubleSpinBox>(a.get(), "param_dbscan_eps")->setValue(1.2);  // mm
  rviz::Config config;
  a->save(config);
  float stored = 0;
  ASSERT_TRUE(config.mapGetFloat("LayerHeight_m", &stored));
  EXPECT_NEAR(stored, 0.0004, 1e-7);  // SI in the .rviz file
  ASSERT_TRUE(config.mapGetChild("Planner").mapGetFloat("dbscan_eps", &stored));
  EXPECT_NEAR(stored, 0.0012, 1e-7);

  auto b = std::make_unique<CellPanel>();
  b->load(config);
  EXPECT_EQ(child<QLineEdit>(b.get(), "part_file")->text(), "/parts/l_shape.stl");
  EXPECT_NEAR(child<QDoubleSpinBox>(b.get(), "layer_height")->value(), 0.4, 1e-6);
  EXPECT_NEAR(child<QDoubleSpinBox>(b.get(), "cycle_height")->value(), 3.2, 1e-6);
  EXPECT_NEAR(child<QDoubleSpinBox>(b.get(), "total_height")->value(), 12.0, 1e-6);
  EXPECT_FALSE(child<QCheckBox>(b.get(), "correction")->isChecked());
  EXPECT_EQ(child<QSpinBox>(b.get(), "seed")->value(), 42);
  EXPECT_NEAR(child<QDoubleSpinBox>(b.get(), "param_dbscan_eps")->value(), 1.2, 1e-6);
}

int main(int argc, char** argv) {
  setenv("QT_QPA_PLATFORM", "offscreen", 0);
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_cell_panel");
  ros::NodeHandle nh;  // keeps the node up between tests
  QApplication app(argc, argv);
  const int result = RUN_ALL_TESTS();
  ros::shutdown();
  return result;
}
