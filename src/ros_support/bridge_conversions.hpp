// laam::ProgramRunner's reports -> RapidBridge's messages (RobotState, JointState, the
// ExecuteProgram result): the bridge's one translation of them.
#pragma once

#include <laam_correction/ExecuteProgramAction.h>
#include <laam_correction/RobotState.h>
#include <sensor_msgs/JointState.h>

#include <algorithm>
#include <string>
#include <vector>

#include "laam_correction/abb/program_runner.hpp"

namespace laam_correction {

/// The runner's status as a RobotState (header left to the caller).
inline RobotState toRobotStateMsg(const laam::RobotStatus& s) {
  RobotState m;
  m.controller_state = s.controller_state;
  m.operation_mode = s.operation_mode;
  m.execution_state = s.execution_state;
  m.program = s.program;
  m.laser_on = s.laser_on;
  m.scan_trigger = s.scan_trigger;
  m.egm_ok = s.egm_ok;
  m.rws_ok = s.rws_ok;
  m.last_event = s.last_event;
  return m;
}

/// EGM joints (robot axes, then external axes; rad) under `names`, as many as both have.
inline sensor_msgs::JointState toJointStateMsg(const laam::EgmState& s, const std::vector<std::string>& names,
                                               const ros::Time& stamp) {
  sensor_msgs::JointState js;
  js.header.stamp = stamp;
  const std::size_t n = std::min(names.size(), s.joints.size() + s.external_joints.size());
  js.name.assign(names.begin(), names.begin() + n);
  for (std::size_t i = 0; i < n; ++i)
    js.position.push_back(i < s.joints.size() ? s.joints[i] : s.external_joints[i - s.joints.size()]);
  return js;
}

/// The ~execute result of a job the runner took up; success = finished, laser off, no error.
inline ExecuteProgramResult toExecuteResult(const laam::ProgramJob& job, const laam::ProgramOutcome& outcome) {
  ExecuteProgramResult result;
  result.success = outcome.finished && outcome.laser_off && !outcome.error;
  result.message = outcome.text;
  result.program = job.modules.front().name;
  result.laser_off_confirmed = outcome.laser_off;
  result.duration = outcome.duration;
  for (const auto& m : job.modules) {  // what the controller ran, for the build record
    result.module_names.push_back(m.name);
    result.module_texts.push_back(m.text);
  }
  return result;
}

}  // namespace laam_correction
