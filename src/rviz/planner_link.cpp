#include "planner_link.hpp"

#include "async_ros.hpp"
#include "planner_params_box.hpp"

#include <dynamic_reconfigure/Reconfigure.h>

#include <QStringList>

#include <cmath>
#include <map>
#include <set>
#include <utility>

namespace laam_correction {

PlannerLink::PlannerLink(ros::NodeHandle nh, const std::string& ns, std::weak_ptr<Mailbox> mailbox,
                         PlannerParamsBox* box, QObject* parent)
    : QObject(parent), nh_(std::move(nh)), ns_(ns), mailbox_(std::move(mailbox)), box_(box) {
  description_sub_ = nh_.subscribe<dynamic_reconfigure::ConfigDescription>(
      ns_ + "/parameter_descriptions", 1,
      [this, weak = mailbox_](const dynamic_reconfigure::ConfigDescription::ConstPtr& msg) {
        if (auto m = weak.lock()) m->post([this, msg] { handleDescription(*msg); });
      });
  subscribeUpdates();
}

// (Re)subscribing to the latched parameter_updates topic also re-reads the planner's values.
void PlannerLink::subscribeUpdates() {
  update_sub_ = nh_.subscribe<dynamic_reconfigure::Config>(
      ns_ + "/parameter_updates", 1, [this, weak = mailbox_](const dynamic_reconfigure::Config::ConstPtr& msg) {
        if (auto m = weak.lock()) m->post([this, msg] { handleUpdate(*msg); });
      });
}

bool PlannerLink::running() const { return update_sub_.getNumPublishers() > 0; }

void PlannerLink::shutdown() {
  description_sub_.shutdown();
  update_sub_.shutdown();
}

void PlannerLink::handleDescription(const dynamic_reconfigure::ConfigDescription& d) {
  std::map<std::string, std::pair<double, double>> range;
  for (const auto& p : d.max.doubles) range[p.name].second = p.value;
  for (const auto& p : d.min.doubles) range[p.name].first = p.value;
  for (const auto& p : d.max.ints) range[p.name].second = p.value;
  for (const auto& p : d.min.ints) range[p.name].first = p.value;
  std::set<std::string> names;
  for (const auto& g : d.groups)
    for (const auto& p : g.parameters) names.insert(p.name);
  const QStringList missing = box_->declare(names, range);
  if (!missing.isEmpty())
    Q_EMIT event(LogSeverity::Warn, "the planner has no parameter(s) " + missing.join(", ") + ": shown greyed");
  Q_EMIT stateChanged();
}

void PlannerLink::handleUpdate(const dynamic_reconfigure::Config& c) {
  std::map<std::string, double> si;
  for (const auto& d : c.doubles) si[d.name] = d.value;
  for (const auto& i : c.ints) si[i.name] = i.value;
  box_->showPlannerValues(si);
}

void PlannerLink::apply() {
  dynamic_reconfigure::Reconfigure srv;
  QStringList shown;
  for (const auto& p : box_->valuesToSend()) {
    if (p.is_int) {
      dynamic_reconfigure::IntParameter ip;
      ip.name = p.name;
      ip.value = static_cast<int>(std::lround(p.si));
      srv.request.config.ints.push_back(ip);
    } else {
      dynamic_reconfigure::DoubleParameter dp;
      dp.name = p.name;
      dp.value = p.si;
      srv.request.config.doubles.push_back(dp);
    }
    shown << p.shown;
  }
  const std::string name = setParametersService();
  pending_ = true;
  Q_EMIT stateChanged();
  Q_EMIT event(LogSeverity::Info, "sending planner parameters: " + shown.join(", "));
  callServiceDetached<dynamic_reconfigure::Reconfigure>(
      name, srv, mailbox_, [this, name](bool ok, const dynamic_reconfigure::Reconfigure& answer) {
        pending_ = false;
        if (ok) {
          box_->setEdited(false);
          handleUpdate(answer.response.config);
          Q_EMIT event(LogSeverity::Info, "the planner took the parameters (next plan uses them)");
        } else {
          Q_EMIT event(LogSeverity::Error,
                       "the planner did not take the parameters: " + QString::fromStdString(name) + " did not answer");
        }
        Q_EMIT stateChanged();
      });
}

void PlannerLink::revert() {
  box_->setEdited(false);
  Q_EMIT event(LogSeverity::Info, "planner parameters: showing the planner's values again");
  subscribeUpdates();
  Q_EMIT stateChanged();
}

}  // namespace laam_correction
