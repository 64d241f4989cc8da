// Shared by the RAPID writer tests (test_rapid_writer*.cpp): test paths and options, golden
// files, rule checkers that return their violations, and a small interpreter of the generated
// subset that records every move with the outputs in force while the robot travels it.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "laam_correction/abb/rapid/rapid_writer.hpp"

namespace rapid_writer_test {

using laam::Point3;
using laam::RapidModule;
using laam::ToolPath;
using laam::ToolSegment;

// --- paths and options ------------------------------------------------------------------------------
ToolSegment seg(const Point3& a, const Point3& b, bool on, int layer = 0, double speed = 0.02);
// Two 30 mm tracks at z = 12.5 mm joined by one 5 mm laser-off travel.
ToolPath twoTrackPath();
// A long path: `count` segments, runs of two laser-on segments and one travel, a jump every 7th
// segment (so connecting moves are inserted), several layers and sub-millimetre coordinates.
ToolPath longPath(std::size_t count);
// TriggEquip lags, powder and gas outputs, positioner angles, split into two modules.
laam::RapidPrintOptions optionsVariant();
// twoTrackPath plus a second layer at a different speed.
ToolPath optionsPath();

// --- files ----------------------------------------------------------------------------------------
std::string readFile(const std::string& path);
// Compares `text` with test/fixtures/rapid/<file>; LAAM_UPDATE_GOLDEN=1 rewrites the file first.
void expectGolden(const std::string& file, const std::string& text);

// --- rule checkers: each returns the list of violations -------------------------------------------
std::vector<std::string> asciiViolations(const std::string& text);
std::vector<std::string> identifierViolations(const std::string& text);
std::vector<std::string> stringViolations(const std::string& text);
// MODULE first, ENDMODULE last, PROC/ENDPROC balanced, no declaration after the first PROC.
std::vector<std::string> structureViolations(const std::string& text);
// Generated comments are wrapped to at most 80 characters per line.
std::vector<std::string> commentWidthViolations(const std::string& text);
std::vector<std::string> allStaticViolations(const std::vector<RapidModule>& modules);
std::string join(const std::vector<std::string>& v);
std::size_t countOccurrences(const std::string& text, const std::string& what);

// --- execution of the generated subset ------------------------------------------------------------
struct ExecMove {
  std::string instruction;  // MoveJ / MoveL / TriggL
  std::string target;       // robtarget name
  std::string xyz;          // "x,y,z" text in mm
  std::string zone;
  double speed_mm_s = 0.0;
  bool switch_on = false;              // a \Start trigger sets an output to 1 at the start of this move
  std::map<std::string, int> outputs;  // during the move
};

struct Execution {
  std::vector<ExecMove> moves;
  std::map<std::string, int> outputs;                // at the end
  std::map<std::string, int> outputs_at_first_move;  // before the first move starts
  std::vector<std::string> errors;
  std::map<std::string, std::size_t> moves_per_routine;
  std::map<std::string, std::size_t> calls_per_routine;
  std::map<std::string, std::size_t> targets_per_module;
  std::vector<std::string> routine_order;  // track routines in call order
};

// Executes main() across all modules, resolving LOCAL data within their module.
Execution execute(const std::vector<RapidModule>& modules);
// "x,y,z" in mm as the writer prints a position.
std::string xyzText(const Point3& p);
// Checks that the executed path matches the tool path, move by move, with the laser output 1
// during exactly the laser-on segments, approach first and retract last.
void expectExecutesPath(const Execution& ex, const ToolPath& path, const std::string& laser);
// Fine rule: fine on the approach, the retract, the last path move and every move that is
// followed by a switch-on; the configured zone everywhere else.
void expectFineRule(const Execution& ex, const std::string& output, const std::string& zone);

}  // namespace rapid_writer_test
