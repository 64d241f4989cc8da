// The ROS side of the "Correction planner parameters" box: the planner's dynamic_reconfigure
// server (/laam/correction_planner) read through its latched description and update topics
// and written through set_parameters, SI on the wire.
#pragma once

#include "log_view.hpp"
#include "mailbox.hpp"

#ifndef Q_MOC_RUN
#include <dynamic_reconfigure/Config.h>
#include <dynamic_reconfigure/ConfigDescription.h>
#include <ros/node_handle.h>
#endif

#include <QObject>
#include <QString>

#include <memory>
#include <string>

namespace laam_correction {

class PlannerParamsBox;

/// Feeds a PlannerParamsBox from the planner and sends its values back on Apply.
class PlannerLink : public QObject {
  Q_OBJECT
 public:
  /// Subscribes on `nh` (the panel's queue) under `ns`; results reach `box` through `mailbox`.
  PlannerLink(ros::NodeHandle nh, const std::string& ns, std::weak_ptr<Mailbox> mailbox, PlannerParamsBox* box,
              QObject* parent = nullptr);

  /// Whether a planner publishes its parameters (the update topic has a publisher).
  bool running() const;
  /// Whether a set_parameters call is in flight.
  bool applyPending() const { return pending_; }
  /// The set_parameters service's name.
  std::string setParametersService() const { return ns_ + "/set_parameters"; }
  /// Stops both subscriptions (before the panel's spinner and queue go away).
  void shutdown();

 public Q_SLOTS:
  /// Sends the box's declared parameters to the planner.
  void apply();
  /// Drops the operator's edits and shows the planner's values again.
  void revert();

 Q_SIGNALS:
  /// Something the operator should read in the log.
  void event(laam_correction::LogSeverity severity, const QString& text);
  /// The planner's parameters or the call state changed: re-evaluate what is enabled.
  void stateChanged();

 private:
  void subscribeUpdates();
  void handleDescription(const dynamic_reconfigure::ConfigDescription& description);
  void handleUpdate(const dynamic_reconfigure::Config& config);

  ros::NodeHandle nh_;
  std::string ns_;
  std::weak_ptr<Mailbox> mailbox_;
  PlannerParamsBox* box_;
  ros::Subscriber description_sub_, update_sub_;
  bool pending_ = false;
};

}  // namespace laam_correction
