// ABB RAPID program generation for the IRC5 (IRB 4400 + IRBP A positioner, laser cladding head,
// Micro-Epsilon line scanner). ROS-free: Eigen and the standard library only.
//
// Units: the whole API is SI -- metres, metres per second, seconds, radians, kilograms. Only the
// generated RAPID text is in the controller's units (mm, mm/s, degrees, kg); the conversion
// happens inside the writer. See docs/rapid.md for the program structure and the rules
// (laser switching, fine/zone points, splitting over routines and modules, loading).
//
// Every generator validates its input and throws std::invalid_argument with a one-line message
// (NaN/inf coordinates, empty path, non-positive speed, bad RAPID identifier, non-ASCII text, ...).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "laam_correction/abb/rapid/rapid_lexicon.hpp"  // isValidRapidIdentifier, formatRapid*
#include "laam_correction/geometry/geometry_types.hpp"
#include "laam_correction/planner/toolpath.hpp"

namespace laam {

/// One generated RAPID module: MODULE name and complete source text.
// `text` is ASCII with '\n' line ends. Save it as `<name>.mod`.
struct RapidModule {
  std::string name;
  std::string text;
};

/// A frame: position (m) and orientation (unit quaternion).
// Position in metres and orientation as a unit quaternion (Eigen order w,x,y,z; it is
// written as RAPID [q1,q2,q3,q4] = [w,x,y,z]). The quaternion is normalised on output.
struct RapidFrame {
  Point3 position = Point3::Zero();                                 // m
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // unitless
};

/// The RAPID tooldata of the head (laser or scanner).
// The TCP is `head_offset + standoff * z_tool`, i.e. the reference point of the
// head (laser nozzle tip, scanner window) in the tool0 (flange) frame, moved by the stand-off
// along the tool's z axis (beam / optical axis). If the TCP was calibrated directly, put it in
// head_offset and set standoff to 0. The default head_offset is a PLACEHOLDER: calibrate it.
struct RapidToolOptions {
  std::string name = "tLaamLaser";
  bool robhold = true;                                              // tool mounted on the robot
  Point3 head_offset = Point3(0.0, 0.0, 0.300);                     // m, tool0 -> nozzle tip
  double standoff = 0.012;                                          // m, nozzle tip -> focus
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // tool frame in tool0
  double mass = 10.0;                                               // kg, must be > 0
  Point3 centre_of_gravity = Point3(0.0, 0.0, 0.150);               // m, in tool0
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();                // kg m^2 (ix, iy, iz)
};

/// The RAPID wobjdata of the work object carried by the positioner.
// With ufprog FALSE the user frame is movable and coordinated with mechanical unit `ufmec`;
// the controller then computes uframe itself (which is why the declaration is PERS).
struct RapidWorkObjectOptions {
  std::string name = "wobjLaam";
  bool robhold = false;
  bool ufprog = false;
  std::string ufmec = "STN1";
  RapidFrame uframe;  // m
  RapidFrame oframe;  // m, object frame in the user frame: the ToolPath's workpiece frame
};

/// What every robtarget gets besides its position.
struct RapidTargetOptions {
  // Tool orientation in the work object. Default [q1..q4] = [0,0,1,0]: 180 deg about y, i.e.
  // the tool z axis (beam) points down (-z of the work object) at the part.
  Eigen::Quaterniond orientation = Eigen::Quaterniond(0.0, 0.0, 1.0, 0.0);
  std::array<int, 4> conf = {0, 0, 0, 0};  // confdata [cf1, cf4, cf6, cfx]
  // Positioner axes (rotational), radians; written in degrees as extjoint eax_a / eax_b.
  // nullopt -> 9E+09 (axis not used). eax_c..eax_f are always 9E+09.
  std::optional<double> positioner_eax_a;  // rad
  std::optional<double> positioner_eax_b;  // rad
};

/// Settings shared by the print and the scan program.
struct RapidCommonOptions {
  std::string module_name = "LAAM_PRINT";    // first module; further ones get _M002, _M003, ...
  std::string routine_prefix = "laamTrack";  // routines <prefix>_0001, <prefix>_0002, ...
  std::string comment;                       // optional free text for the module header
  RapidToolOptions tool;
  RapidWorkObjectOptions wobj;
  RapidTargetOptions target;
  double travel_speed = 0.05;                 // m/s: approach, retract and every laser-off (travel) move
  std::string zone = "z1";                    // zonedata for every move the fine rule does not make `fine`
  double approach_height = 0.05;              // m: safe point this far above (+z wobj) the first target
  double retract_height = 0.05;               // m: retract point this far above the last target
  bool conf_monitoring = false;               // false: ConfJ\Off + ConfL\Off (confdata is only a hint)
  std::string laser_output = "doLaserOn";     // digital output that switches the laser
  std::size_t max_targets_per_routine = 500;  // move instructions (= targets) per routine
  std::size_t max_targets_per_module = 2000;  // robtarget declarations per module
  // Controller-side interlock (docs/controller_setup.md). true: the first module carries the
  // event routine laamOutputsOff (the program's outputs and interlock_outputs off; the site
  // registers it for STOP, QSTOP, RESTART, RESET and POWER_ON) and a PC heartbeat watchdog: a
  // TRAP on every edge of heartbeat_output (which the bridge toggles over RWS) and a cyclic ITimer
  // TRAP that, once no edge came for heartbeat_limit, switches those outputs off, stops the robot
  // (StopMove), logs it (ErrWrite) and ends the program (EXIT). false: neither (offline twin).
  bool interlock = true;
  std::string heartbeat_output = "doLaamHeartbeat";  // virtual digital output the bridge toggles
  double heartbeat_limit = 0.5;         // s, controller clock: outputs off no later than this after the last edge
  double heartbeat_check_period = 0.1;  // s, ITimer period (RAPID: >= 0.1 s cyclic); limit >= 2x this
  std::vector<std::string> interlock_outputs = {"doScanTrigger"};  // also off (the other program's output)
};

/// Settings of the print program: laser lags and switching, process outputs.
struct RapidPrintOptions : RapidCommonOptions {
  // Equipment lag of the laser, seconds. 0 -> TriggIO (switch exactly at the path position);
  // non-zero -> TriggEquip with this EquipLag (positive: the output is set this long before the
  // TCP reaches the position). Lags beyond the controller's "Event Preset Time" need that
  // system parameter raised.
  double laser_on_lag = 0.0;   // s
  double laser_off_lag = 0.0;  // s
  // Powder / shielding-gas outputs (optional, e.g. {"doPowderOn", "doGasOn"}): set 0 at the
  // start of main, 1 after the approach (followed by process_settle_time), 0 at the end.
  std::vector<std::string> process_outputs;
  double process_settle_time = 0.0;  // s, WaitTime after switching the process outputs on
  // false: travel (laser-off) segments move at travel_speed. true: at their own segment speed.
  bool travel_uses_segment_speed = false;
  // How the laser is switched:
  //  Trigger    - TriggL + TriggIO/TriggEquip at the path positions; a track ends in `zone`
  //               (no stop), so its end is "flying".
  //  FinePoints - SetDO at standstill: the track start is a fine point, then `SetDO on`,
  //               `WaitTime fine_point_dwell`, the track; the track end is a fine point (the robot
  //               stops and settles with the laser on), then `SetDO off`. Every track then has
  //               the trapezoidal speed profile and the dwell of laam::MotionProfile, which the
  //               deposition twin was calibrated with (docs/rapid.md).
  /// How the laser output is switched (see above).
  enum class LaserSwitching { Trigger, FinePoints };
  LaserSwitching laser_switching = LaserSwitching::Trigger;
  double fine_point_dwell = 0.025;  // s, FinePoints: WaitTime with the laser on before each track
};

/// One straight scan pass of the sensor TCP, workpiece frame, metres.
struct ScanPass {
  Point3 start = Point3::Zero();
  Point3 end = Point3::Zero();
};

/// Settings of the scan program.
struct RapidScanOptions : RapidCommonOptions {
  /// Scan defaults: module LAAM_SCAN, routines laamScan_*, tool tLaamScanner, stand-off 0.
  RapidScanOptions();
  double scan_speed = 0.02;                           // m/s along every pass
  std::string scan_trigger_output = "doScanTrigger";  // 1 during a pass, 0 otherwise
};

/// Print program: main() in the first module, track routines in that and further modules.
// Laser-on segments move at their own speed; see docs/rapid.md. Throws std::invalid_argument.
std::vector<RapidModule> generateRapidPrintProgram(const ToolPath& path, const RapidPrintOptions& options = {});

/// Scan program: the sensor sweeps every pass at scan_speed with the scan trigger on.
// Sweeps the sensor over `passes` in order at scan_speed, scan trigger on during
// each pass, laser off throughout. Throws std::invalid_argument.
std::vector<RapidModule> generateRapidScanProgram(const std::vector<ScanPass>& passes,
                                                  const RapidScanOptions& options = {});

/// IRC5 program file (.pgf, XML) that loads every module at once.
// Lists `<name>.mod` of every module in order: loading it on the
// FlexPendant / in RobotStudio ("Load program") loads all modules into the task at once.
std::string makeRapidProgramFile(const std::vector<RapidModule>& modules);

/// Writes the modules and the program file to a directory; returns the written paths.
// Writes every module to `<directory>/<name>.mod` and the program file to
// `<directory>/<program_name>.pgf`; returns the written paths (program file last). The
// directory must exist. Throws std::invalid_argument (bad name) or std::runtime_error (I/O).
std::vector<std::string> writeRapidProgram(const std::vector<RapidModule>& modules, const std::string& directory,
                                           const std::string& program_name);

}  // namespace laam
