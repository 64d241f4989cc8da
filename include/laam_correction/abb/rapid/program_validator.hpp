// Checks a program request before anything is sent to the robot controller. ROS-free.
//
// A tool path (print) or a scan pass program is accepted only if
//   * every point (segment start and end) lies inside the work envelope, an axis-aligned box in
//     the workpiece frame (metres), and every coordinate is finite;
//   * every speed is finite and within the limits (m/s): laser-on segments at most
//     max_deposition_speed, travel segments at most max_travel_speed, all at least min_speed;
//   * the laser is on only on segments marked for deposition: a scan program has no laser-on
//     segment at all, and the generated RAPID text switches the laser output on exactly once per
//     deposition track (TriggL with trLaserOn), off once per track (trLaserOff), and never with
//     a plain `SetDO <laser>, 1`.
// The first violation found is returned as one plain sentence naming the segment index (0-based)
// and the values with their units; nothing is modified.
#pragma once

#include <string>
#include <vector>

#include "laam_correction/abb/rapid/rapid_writer.hpp"
#include "laam_correction/geometry/geometry_types.hpp"
#include "laam_correction/planner/toolpath.hpp"

namespace laam {

/// Limits a program request must respect (work envelope, speeds, size).
struct ProgramLimits {
  Point3 envelope_min = Point3(-0.25, -0.25, -0.01);  // m, workpiece frame
  Point3 envelope_max = Point3(0.25, 0.25, 0.30);     // m, workpiece frame
  double min_speed = 1e-3;                            // m/s, every segment
  double max_deposition_speed = 0.05;                 // m/s, laser-on segments (Table 1 prints at 0.02)
  double max_travel_speed = 0.25;                     // m/s, laser-off segments and travel moves
  std::size_t max_segments = 100000;                  // segments in one request
};

/// Outcome of a check: ok, or the first violation as one sentence.
struct ValidationResult {
  bool ok = true;
  std::string reason;  // empty when ok
  /// True when ok.
  explicit operator bool() const { return ok; }
};

/// Throws std::invalid_argument if the limits themselves are inconsistent (min > max, NaN, ...).
void checkProgramLimits(const ProgramLimits& limits);

/// A print tool path: envelope, speeds, non-empty, at least one laser-on segment.
ValidationResult validatePrintPath(const ToolPath& path, const ProgramLimits& limits);
/// Scan passes: envelope, scan speed, no laser at all (`path` segments are the passes).
ValidationResult validateScanPath(const ToolPath& path, double scan_speed, const ProgramLimits& limits);
/// The approach / retract points the generator adds must be inside the envelope too.
// They lie approach_height / retract_height above the first / last target.
ValidationResult validateApproachRetract(const ToolPath& path, double approach_height, double retract_height,
                                         const ProgramLimits& limits);

/// Number of deposition tracks the RAPID writer makes of `path`.
// docs/rapid.md: maximal runs of
// laser-on moves; a laser-off segment, even a dropped zero-length one, or a gap of 1 um or more
// starts a new track).
std::size_t countDepositionTracks(const ToolPath& path);

/// Checks the laser switching of the generated modules against the path.
// Trigger: laser switched on `expected_tracks` times by TriggL ... trLaserOn, off as often by
// trLaserOff, never by SetDO <laser_output>, 1.
// FinePoints: `SetDO <laser_output>, 1` exactly `expected_tracks` times, never a laser trigger;
// after each switch-on only an optional WaitTime and MoveL instructions until
// `SetDO <laser_output>, 0`, which directly follows a MoveL ending in `fine` (the robot stands
// still when the laser switches), all inside one routine.
ValidationResult validateRapidLaserSwitching(
    const std::vector<RapidModule>& modules, const std::string& laser_output, std::size_t expected_tracks,
    RapidPrintOptions::LaserSwitching switching = RapidPrintOptions::LaserSwitching::Trigger);

}  // namespace laam
