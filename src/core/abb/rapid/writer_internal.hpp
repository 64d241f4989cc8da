// Private to the RAPID writer (rapid_writer*.cpp): input checks, RAPID data text, the program
// model the generators fill and the layout / emission steps that turn it into modules.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "laam_correction/abb/rapid/rapid_lexicon.hpp"
#include "laam_correction/abb/rapid/rapid_writer.hpp"

namespace laam {
namespace rapid {
namespace writer {

// --- limits ---------------------------------------------------------------------------------------
constexpr std::size_t kCommentWidth = 76;  // wrap width of generated comment text
constexpr double kMaxCoordinate = 10.0;    // m: larger is a unit error (mm passed as m)
constexpr double kMaxSpeed = 7.0;          // m/s: v7000, the largest predefined speeddata
constexpr double kMinSpeed = 1e-6;         // m/s: 0.001 mm/s, the output resolution
constexpr double kMaxLag = 1.0;            // s: TriggEquip EquipLag sanity bound
constexpr double kMaxSettleTime = 3600.0;  // s
constexpr const char* kApproachName = "pLaamApproach";
constexpr const char* kRetractName = "pLaamRetract";
constexpr const char* kTravelSpeedName = "vLaamTravel";
constexpr const char* kEventRoutineName = "laamOutputsOff";  // docs/controller_setup.md: SYS / Event Routine

// Throws std::invalid_argument("RAPID writer: " + message).
[[noreturn]] void fail(const std::string& message);

// --- input checks (rapid_writer_data.cpp) ---------------------------------------------------------
bool isPrintableAscii(const std::string& s);
void requireIdentifier(const std::string& name, const std::string& what);
void requireFinite(double v, const std::string& what);
void requirePoint(const Point3& p, const std::string& what);
void requireSpeed(double v, const std::string& what);
void requireNonNegative(double v, double max, const std::string& what, const std::string& unit);
// Options shared by print and scan programs.
void validateCommon(const RapidCommonOptions& o);
// Digital outputs: valid identifiers, none listed twice (case-insensitively).
void requireOutputs(const std::vector<std::string>& outputs);

// --- RAPID text (rapid_writer_data.cpp) -----------------------------------------------------------
std::string mm(double metres);
// A RAPID string literal, quotes included: printable ASCII only, '"' and '\' doubled.
std::string rapidString(const std::string& value, const std::string& what);
// Comment lines ("! text"), wrapped at kCommentWidth; printable ASCII only.
void appendComment(std::string& out, const std::string& indent, const std::string& text, const std::string& what);
std::string quaternionText(const Eigen::Quaterniond& q, const std::string& what);
std::string positionText(const Point3& p);
std::string frameText(const RapidFrame& f, const std::string& what);
std::string padded(std::size_t n, std::size_t width);
std::string robtargetText(const Point3& p, const RapidTargetOptions& t);
std::string toolText(const RapidToolOptions& t);
std::string wobjText(const RapidWorkObjectOptions& w);
// The declaration value of a speeddata with v_tcp in m/s: "[v_tcp,v_ori,v_leax,v_reax]".
std::string speedText(double speed);
// TriggIO (lag 0) or TriggEquip set-up of `name`, at the start or the end of the TriggL.
std::string triggText(const std::string& name, bool at_start, double lag, const std::string& output, int value);

// --- program model ----------------------------------------------------------------------------------
struct Move {
  Point3 target = Point3::Zero();  // m, work object
  bool on = false;                 // switched output is 1 during this move
  bool run_start = false;          // switch on at the start of this move
  bool run_end = false;            // switch off at the end of this move (computed)
  std::string speed;               // speeddata name
  std::string comment;             // emitted before the move when not empty
};

struct Program {
  const RapidCommonOptions* options = nullptr;
  std::string kind;                 // "print" / "scan": header text
  std::vector<std::string> header;  // extra header comment lines
  std::vector<Move> moves;
  std::vector<std::pair<std::string, double>> speeds;  // name, m/s, in order of first use
  std::string switched_output;                         // laser (print) or scan trigger (scan)
  std::string trig_on = kLaserOnTrigger;
  std::string trig_off = kLaserOffTrigger;
  double on_lag = 0.0;                       // s
  double off_lag = 0.0;                      // s
  std::vector<std::string> off_outputs;      // SetDO 0 at the start and end of main, in order
  std::vector<std::string> process_outputs;  // SetDO 1 after the approach
  double settle_time = 0.0;                  // s
  bool fine_point_switching = false;         // SetDO at fine points instead of triggers
  double fine_point_dwell = 0.0;             // s, WaitTime after switching on at a fine point
};

// The speeddata name for `speed` (m/s), declared on first use: `base` + a number if `numbered`.
std::string speedNameFor(std::vector<std::pair<std::string, double>>& speeds,
                         std::map<long long, std::string>& by_value, double speed, const std::string& base,
                         bool numbered);

// --- layout (rapid_writer_layout.cpp) -------------------------------------------------------------
struct RoutinePlan {
  std::string name;
  std::size_t first = 0;  // move index range [first, last)
  std::size_t last = 0;
};

struct ModulePlan {
  std::string name;
  std::vector<std::size_t> routines;  // indices into Layout::routines
};

struct GroupPlan {
  std::string name;
  std::vector<std::string> calls;  // track routines it calls, in order
};

struct Layout {
  std::vector<bool> fine;             // per move: ends in `fine` rather than the zone
  std::vector<RoutinePlan> routines;  // track routines, in call order
  std::vector<ModulePlan> modules;    // the first one holds main
  std::vector<GroupPlan> groups;      // empty unless main would call too many routines
  std::size_t target_width = 6;
  // Generated robtarget name of move i: "pT" + zero-padded number.
  std::string targetName(std::size_t i) const { return "pT" + padded(i + 1, target_width); }
};

// Marks the ends of laser runs, applies the fine rule, splits the moves over routines and
// modules and checks that every name is unique. Throws std::invalid_argument.
Layout planLayout(Program& prog);

// --- emission (rapid_writer_emit.cpp, rapid_writer_interlock.cpp) ---------------------------------
std::vector<RapidModule> emit(Program& prog);
// The interlock options are valid and its names are free; throws std::invalid_argument.
void validateInterlock(const RapidCommonOptions& o, const std::vector<std::string>& program_outputs);
// Outputs the interlock switches off: the program's own, then interlock_outputs (no repeats).
std::vector<std::string> interlockOutputs(const Program& prog);
// Declarations (module level), the set-up at the start of main, and the routines (event routine,
// the heartbeat TRAPs) of the interlock; empty strings when options.interlock is false.
std::string interlockData(const Program& prog);
std::string interlockSetup(const Program& prog);
std::string interlockRoutines(const Program& prog);

}  // namespace writer
}  // namespace rapid
}  // namespace laam
