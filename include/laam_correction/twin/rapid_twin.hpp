// A tool path deposited on the twin with the emulated controller's motion, offline: the path is
// written as the cell's RAPID print program (rapid_writer.hpp), run by the RAPID interpreter
// (rapid_interpreter.hpp, the same code as abb_controller_emulator) on its 4 ms motion cycle,
// and the laser TCP is fed to the twin every `sample_period` with the laser output's exact
// switch times (TwinFollower), as the cell's ProcessTwin gets them from joint states and
// RobotState. Offline runs and the simulated cell therefore build the same part.
// ROS-free; SI units (m, s).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "laam_correction/abb/rapid/rapid_interpreter.hpp"
#include "laam_correction/abb/rapid/rapid_writer.hpp"
#include "laam_correction/planner/toolpath.hpp"
#include "laam_correction/twin/deposition_twin.hpp"

namespace laam {

/// How the offline twin moves through RAPID: the program's options and the controller model.
struct RapidMotion {
  RapidPrintOptions program;         // tool, work object, speeds, zone (the cell: config/bridge.yaml)
  rapid::MotionConfig controller;    // the emulator's motion model (cell.launch: 0.5 m/s^2, 25 ms settle)
  double sample_period = 0.02;       // s, TCP samples for the twin (the cell: one per EGM message, 50 Hz)
  double max_program_time = 3600.0;  // s of controller time; a program running longer is an error
  /// The simulated cell's values (cell.launch, config/bridge.yaml).
  RapidMotion();  // the simulated cell's values (cell.launch, config/bridge.yaml)
};

/// The digital outputs the print program uses (laser, then process outputs).
std::vector<std::string> rapidSignals(const RapidMotion& motion);
/// A controller task with the motion model and signals of `motion`, robot at its initial joints.
std::unique_ptr<rapid::RapidTask> makeRapidTask(const RapidMotion& motion);

/// Runs `path` through RAPID on a controller clock starting at t (s, the twin's clock) and
/// returns the end time. The robot starts where the previous call left it (`task` keeps the
/// joint state between calls); pass the same task for every layer of a build.
/// Throws std::invalid_argument (empty or unwritable path), std::runtime_error (the program
/// fails on the controller, e.g. a target out of reach, or exceeds max_program_time).
double executeToolPathThroughRapid(DepositionTwin& twin, rapid::RapidTask& task, const ToolPath& path,
                                   const RapidMotion& motion, double t);

}  // namespace laam
