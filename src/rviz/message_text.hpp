// What the panel shows of each ROS message: the messages translated into the widgets' plain
// types and into the operator's words.
#pragma once

#include "progress_view.hpp"

#include <actionlib/client/simple_client_goal_state.h>
#include <laam_correction/BuildPartAction.h>
#include <laam_correction/DefectReport.h>
#include <laam_correction/RobotState.h>

#include <QString>

namespace laam_correction {

/// A BuildPart feedback as the progress view takes it.
BuildProgress toBuildProgress(const laam_correction::BuildPartFeedback& fb);
/// A DefectReport's timing fields.
PlanTiming toPlanTiming(const laam_correction::DefectReport& report);
/// The controller line of the Cell box: state, mode, execution, program, link faults.
QString robotStateText(const laam_correction::RobotState& state);
/// Whether a robot `last_event` reads like trouble (fault, error, stop).
bool robotEventIsBad(const QString& event);
/// A goal state in the operator's words ("finished", "cancelled", ...).
QString goalStateWords(const actionlib::SimpleClientGoalState& state);
/// The log line of a finished goal: its state, the result's message and, on success, the numbers.
QString buildDoneText(const actionlib::SimpleClientGoalState& state, const laam_correction::BuildPartResult* result);
/// The log line of a plan report.
QString planReportText(const laam_correction::DefectReport& report);
/// The log line of a goal sent.
QString goalSentText(const laam_correction::BuildPartGoal& goal);

}  // namespace laam_correction
