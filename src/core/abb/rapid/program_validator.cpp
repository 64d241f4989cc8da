// Program request checks before upload; see include/laam_correction/abb/rapid/program_validator.hpp.
#include "laam_correction/abb/rapid/program_validator.hpp"

#include <cmath>
#include <iomanip>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "laam_correction/abb/rapid/rapid_lexicon.hpp"

namespace laam {
namespace {

// The writer drops moves shorter than this and uses these trigger names (one lexicon for both).
using rapid::kMinMoveLength;
const std::string kOn = rapid::kLaserOnTrigger;
const std::string kOff = rapid::kLaserOffTrigger;

ValidationResult reject(const std::string& reason) { return {false, reason}; }

std::string fmt(double v, int decimals = 4) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << std::fixed << std::setprecision(decimals) << v;
  return s.str();
}

std::string pointText(const Point3& p) { return "(" + fmt(p.x()) + ", " + fmt(p.y()) + ", " + fmt(p.z()) + ") m"; }

ValidationResult checkPoint(const Point3& p, const std::string& what, const ProgramLimits& l) {
  if (!p.allFinite()) return reject(what + " is not finite");
  static const char* axis = "xyz";
  for (int i = 0; i < 3; ++i) {
    if (p[i] < l.envelope_min[i] || p[i] > l.envelope_max[i]) {
      return reject(what + " " + pointText(p) + " is outside the work envelope: " + axis[i] + " must be in [" +
                    fmt(l.envelope_min[i]) + ", " + fmt(l.envelope_max[i]) + "] m");
    }
  }
  return {};
}

ValidationResult checkSpeed(double v, double max, const std::string& what, const ProgramLimits& l) {
  if (!std::isfinite(v)) return reject(what + " speed is not finite");
  if (v < l.min_speed)
    return reject(what + " speed " + fmt(v) + " m/s is below the minimum " + fmt(l.min_speed) + " m/s");
  if (v > max) return reject(what + " speed " + fmt(v) + " m/s exceeds the limit " + fmt(max) + " m/s");
  return {};
}

ValidationResult checkSegments(const ToolPath& path, const ProgramLimits& l) {
  if (path.segments.empty()) return reject("the program has no segments");
  if (path.segments.size() > l.max_segments) {
    return reject("the program has " + std::to_string(path.segments.size()) + " segments, more than the limit " +
                  std::to_string(l.max_segments));
  }
  for (std::size_t i = 0; i < path.segments.size(); ++i) {
    const ToolSegment& s = path.segments[i];
    const std::string name = "segment " + std::to_string(i);
    if (auto r = checkPoint(s.start, name + " start", l); !r) return r;
    if (auto r = checkPoint(s.end, name + " end", l); !r) return r;
  }
  return {};
}

}  // namespace

void checkProgramLimits(const ProgramLimits& l) {
  if (!l.envelope_min.allFinite() || !l.envelope_max.allFinite())
    throw std::invalid_argument("work envelope is not finite");
  for (int i = 0; i < 3; ++i)
    if (!(l.envelope_min[i] < l.envelope_max[i]))
      throw std::invalid_argument("work envelope min must be below max on every axis");
  if (!(l.min_speed > 0.0) || !(l.max_deposition_speed >= l.min_speed) || !(l.max_travel_speed >= l.min_speed))
    throw std::invalid_argument("speed limits must satisfy 0 < min_speed <= max speeds");
  if (l.max_segments == 0) throw std::invalid_argument("max_segments must be > 0");
}

ValidationResult validatePrintPath(const ToolPath& path, const ProgramLimits& l) {
  if (auto r = checkSegments(path, l); !r) return r;
  bool any_on = false;
  for (std::size_t i = 0; i < path.segments.size(); ++i) {
    const ToolSegment& s = path.segments[i];
    const std::string name = "segment " + std::to_string(i) + (s.laser_on ? " (laser on)" : " (travel)");
    if (auto r = checkSpeed(s.speed, s.laser_on ? l.max_deposition_speed : l.max_travel_speed, name, l); !r) return r;
    if (s.layer < 0) return reject(name + " has a negative layer index " + std::to_string(s.layer));
    any_on = any_on || (s.laser_on && (s.end - s.start).norm() >= kMinMoveLength);
  }
  if (!any_on) return reject("a print program needs at least one laser-on segment of 1 um or more");
  return {};
}

ValidationResult validateScanPath(const ToolPath& path, double scan_speed, const ProgramLimits& l) {
  if (auto r = checkSegments(path, l); !r) return r;
  if (auto r = checkSpeed(scan_speed, l.max_travel_speed, "scan", l); !r) return r;
  for (std::size_t i = 0; i < path.segments.size(); ++i) {
    const ToolSegment& s = path.segments[i];
    if (s.laser_on) {
      return reject("segment " + std::to_string(i) + " of a scan program has the laser on; a scan never deposits");
    }
    if ((s.end - s.start).norm() < kMinMoveLength)
      return reject("scan pass " + std::to_string(i) + " is shorter than 1 um");
  }
  return {};
}

ValidationResult validateApproachRetract(const ToolPath& path, double approach_height, double retract_height,
                                         const ProgramLimits& l) {
  if (path.segments.empty()) return reject("the program has no segments");
  const Point3 up(0.0, 0.0, 1.0);
  if (auto r = checkPoint(path.segments.front().start + approach_height * up, "the approach point", l); !r) return r;
  if (auto r = checkPoint(path.segments.back().end + retract_height * up, "the retract point", l); !r) return r;
  return {};
}

std::size_t countDepositionTracks(const ToolPath& path) {
  std::size_t tracks = 0;
  bool previous_on = false;
  Point3 previous_end = Point3::Zero();
  bool have_previous = false;
  for (const ToolSegment& s : path.segments) {
    if ((s.end - s.start).norm() < kMinMoveLength) {
      if (!s.laser_on) previous_on = false;  // a dropped travel segment still ends a track
      continue;
    }
    if (s.laser_on) {
      const bool gap = !have_previous || (s.start - previous_end).norm() >= kMinMoveLength;
      if (!previous_on || gap) ++tracks;
    }
    previous_on = s.laser_on;
    previous_end = s.end;
    have_previous = true;
  }
  return tracks;
}

namespace {

// Statements of a module, comments removed and trimmed, with their 1-based line numbers.
std::vector<std::pair<std::size_t, std::string>> statements(const RapidModule& m) {
  std::vector<std::pair<std::size_t, std::string>> out;
  std::istringstream lines(m.text);
  std::string line;
  std::size_t number = 0;
  while (std::getline(lines, line)) {
    ++number;
    bool in_string = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '"') in_string = !in_string;
      if (line[i] == '!' && !in_string) {
        line.resize(i);
        break;
      }
    }
    const auto b = line.find_first_not_of(" \t"), e = line.find_last_not_of(" \t\r");
    if (b != std::string::npos) out.emplace_back(number, line.substr(b, e - b + 1));
  }
  return out;
}

ValidationResult validateFinePointSwitching(const std::vector<RapidModule>& modules, const std::string& laser_output,
                                            std::size_t expected_tracks) {
  // Statements in text order across modules: the writer emits routines in the order they are
  // called, so the previous motion instruction in the text is the previous one executed.
  const auto flags = std::regex::ECMAScript | std::regex::icase;
  const std::regex set_on("^SetDO\\s+" + laser_output + "\\s*,\\s*1\\s*;", flags);
  const std::regex set_off("^SetDO\\s+" + laser_output + "\\s*,\\s*0\\s*;", flags);
  const std::regex trigger("\\b(" + kOn + "|" + kOff + ")\\b|\\\\DOp\\s*:=\\s*" + laser_output + "\\b", flags);
  const std::regex wait("^WaitTime\\s+[0-9.]+\\s*;", flags);
  const std::regex motion("^(MoveL|MoveJ|MoveAbsJ|MoveC|TriggL|TriggJ|TriggC)\\s", flags);
  const std::regex linear("^MoveL\\s", flags);
  const std::regex fine("^Move(L|J|AbsJ)\\s.*,\\s*fine\\s*,", flags);
  const std::regex structure("^(PROC|LOCAL\\s+PROC|ENDPROC|MODULE|ENDMODULE)\\b", flags);
  std::size_t n_on = 0, moves = 0;
  bool on = false, may_wait = false;
  std::string last_motion;
  std::string where;
  for (const RapidModule& m : modules) {
    for (const auto& [line, text] : statements(m)) {
      where = "module " + m.name + " line " + std::to_string(line);
      if (std::regex_search(text, trigger))
        return reject(where + " switches " + laser_output + " by a trigger, but the program uses fine-point switching");
      if (std::regex_search(text, set_on)) {
        if (on) return reject(where + " switches " + laser_output + " on while it is on");
        if (!std::regex_search(last_motion, fine))
          return reject(where + " switches " + laser_output + " on where the robot is not standing at a fine point");
        on = may_wait = true;
        moves = 0;
        ++n_on;
      } else if (std::regex_search(text, set_off)) {
        if (on && (moves == 0 || !std::regex_search(last_motion, fine)))
          return reject(where + " switches " + laser_output + " off after a move that does not end in a fine point");
        on = false;
      } else if (std::regex_search(text, motion)) {
        if (on && !std::regex_search(text, linear))
          return reject(where + ": only MoveL may move the robot while " + laser_output + " is on");
        last_motion = text;
        if (on) ++moves;
        may_wait = false;
      } else if (on && std::regex_search(text, wait)) {
        if (!may_wait) return reject(where + " waits with " + laser_output + " on in the middle of a track");
        may_wait = false;
      } else if (on && !std::regex_search(text, structure)) {
        return reject(where + ": after switching " + laser_output +
                      " on, only MoveL instructions may follow until "
                      "it is switched off");
      }
    }
  }
  if (on) return reject(where + ": the program ends with " + laser_output + " on");
  if (n_on != expected_tracks)
    return reject("the RAPID program switches the laser on " + std::to_string(n_on) + " times, but the path has " +
                  std::to_string(expected_tracks) + " deposition tracks");
  return {};
}

}  // namespace

ValidationResult validateRapidLaserSwitching(const std::vector<RapidModule>& modules, const std::string& laser_output,
                                             std::size_t expected_tracks, RapidPrintOptions::LaserSwitching switching) {
  if (!isValidRapidIdentifier(laser_output))
    return reject("laser output '" + laser_output + "' is not a RAPID identifier");
  if (switching == RapidPrintOptions::LaserSwitching::FinePoints)
    return validateFinePointSwitching(modules, laser_output, expected_tracks);
  // RAPID is case-insensitive; statements are matched per line with comments removed (the
  // writer puts every statement on one line).
  const auto flags = std::regex::ECMAScript | std::regex::icase;
  const std::regex set_on("\\bSetDO\\s+" + laser_output + "\\s*,\\s*1\\s*;", flags);
  const std::regex on("^\\s*TriggL\\b.*\\b" + kOn + "\\b", flags);
  const std::regex off("^\\s*TriggL\\b.*\\b" + kOff + "\\b", flags);
  const std::regex any_setup("^\\s*Trigg(IO|Equip)\\s+" + kOn + "\\b", flags);
  const std::regex good_setup(
      "^\\s*Trigg(IO|Equip)\\s+" + kOn + "\\b.*\\\\DOp\\s*:=\\s*" + laser_output + "\\s*,\\s*1\\s*;", flags);
  std::size_t n_on = 0, n_off = 0;
  for (const RapidModule& m : modules) {
    for (const auto& [number, line] : statements(m)) {
      const std::string where = "module " + m.name + " line " + std::to_string(number);
      if (std::regex_search(line, set_on))
        return reject(where + " sets " + laser_output + " on outside a path trigger");
      if (std::regex_search(line, any_setup) && !std::regex_search(line, good_setup))
        return reject(where + " has a " + kOn + " set-up that does not switch " + laser_output + " on");
      if (std::regex_search(line, on)) ++n_on;
      if (std::regex_search(line, off)) ++n_off;
    }
  }
  if (n_on != expected_tracks || n_off != expected_tracks) {
    return reject("the RAPID program switches the laser on " + std::to_string(n_on) + " and off " +
                  std::to_string(n_off) + " times, but the path has " + std::to_string(expected_tracks) +
                  " deposition tracks");
  }
  return {};
}

}  // namespace laam
