// ABB RAPID program generation; see include/laam_correction/abb/rapid/rapid_writer.hpp and docs/rapid.md.
#include "laam_correction/abb/rapid/rapid_writer.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace laam {

namespace {

// --- limits and constants ---------------------------------------------------------------------
constexpr std::size_t kMaxIdentifierLength = 32;  // RAPID identifiers
constexpr std::size_t kMaxStringLength = 80;      // RAPID string values
constexpr std::size_t kCommentWidth = 76;         // wrap width of generated comment text
constexpr double kMinMoveLength = 1e-6;           // m: shorter segments are dropped, gaps joined
constexpr double kMaxCoordinate = 10.0;           // m: larger is a unit error (mm passed as m)
constexpr double kMaxSpeed = 7.0;                 // m/s: v7000, the largest predefined speeddata
constexpr double kMinSpeed = 1e-6;                // m/s: 0.001 mm/s, the output resolution
constexpr double kMaxLag = 1.0;                   // s: TriggEquip EquipLag sanity bound
constexpr double kMaxSettleTime = 3600.0;         // s
// speeddata besides v_tcp, as in the predefined v-data: v_ori deg/s, v_leax mm/s, v_reax deg/s.
constexpr const char* kSpeedTail = ",500.000,5000.000,1000.000]";
constexpr const char* kUnusedAxis = "9E+09";
constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void fail(const std::string& message) {
  throw std::invalid_argument("RAPID writer: " + message);
}

std::string upper(std::string s) {
  for (char& c : s) {
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  }
  return s;
}

bool isReservedWord(const std::string& name) {
  static const std::set<std::string> kReserved = {
      "ALIAS",   "AND",      "BACKWARD", "CASE",     "CONNECT",   "CONST",   "DEFAULT",
      "DIV",     "DO",       "ELSE",     "ELSEIF",   "ENDFOR",    "ENDFUNC", "ENDIF",
      "ENDMODULE", "ENDPROC", "ENDRECORD", "ENDTEST", "ENDTRAP",  "ENDWHILE", "ERROR",
      "EXIT",    "FALSE",    "FOR",      "FROM",     "FUNC",      "GOTO",    "IF",
      "INOUT",   "LOCAL",    "MOD",      "MODULE",   "NOSTEPIN",  "NOT",     "NOVIEW",
      "OR",      "PERS",     "PROC",     "RAISE",    "READONLY",  "RECORD",  "RETRY",
      "RETURN",  "STEP",     "SYSMODULE", "TEST",    "THEN",      "TO",      "TRAP",
      "TRUE",    "TRYNEXT",  "UNDO",     "VAR",      "VIEWONLY",  "WHILE",   "WITH",
      "XOR"};
  return kReserved.count(upper(name)) > 0;
}

bool isPrintableAscii(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) {
    const unsigned char u = static_cast<unsigned char>(c);
    return u >= 0x20 && u <= 0x7E;
  });
}

void requireIdentifier(const std::string& name, const std::string& what) {
  if (!isValidRapidIdentifier(name)) {
    std::string shown = isPrintableAscii(name) ? name : std::string("<non-ASCII text>");
    fail(what + " '" + shown +
         "' is not a valid RAPID identifier (1-32 chars, letter first, then letters, digits or _, "
         "not a reserved word)");
  }
}

// A RAPID string literal, quotes included: printable ASCII only, '"' and '\' doubled.
std::string rapidString(const std::string& value, const std::string& what) {
  if (!isPrintableAscii(value)) fail(what + " must be printable ASCII");
  std::string escaped;
  for (char c : value) {
    if (c == '"' || c == '\\') escaped += c;
    escaped += c;
  }
  if (escaped.size() > kMaxStringLength) {
    fail(what + " is longer than " + std::to_string(kMaxStringLength) + " characters");
  }
  return "\"" + escaped + "\"";
}

// Comment lines ("! text"), wrapped at kCommentWidth; printable ASCII only.
void appendComment(std::string& out, const std::string& indent, const std::string& text,
                   const std::string& what) {
  if (!isPrintableAscii(text)) {
    fail(what + " must be printable ASCII (no control characters, no non-ASCII)");
  }
  std::string line;
  auto flush = [&]() {
    out += indent + "!" + (line.empty() ? "" : " " + line) + "\n";
    line.clear();
  };
  std::size_t i = 0;
  bool any = false;
  while (i < text.size()) {
    while (i < text.size() && text[i] == ' ') ++i;
    std::size_t j = i;
    while (j < text.size() && text[j] != ' ') ++j;
    std::string word = text.substr(i, j - i);
    i = j;
    while (!word.empty()) {
      const std::size_t room = line.empty()                        ? kCommentWidth
                               : line.size() + 1 >= kCommentWidth ? 0
                                                                   : kCommentWidth - line.size() - 1;
      if (word.size() <= room) {
        line += (line.empty() ? "" : " ") + word;
        word.clear();
      } else if (line.empty()) {  // a single word longer than a line
        line = word.substr(0, kCommentWidth);
        word = word.substr(kCommentWidth);
        flush();
      } else {
        flush();
      }
      any = true;
    }
  }
  if (!line.empty() || !any) flush();
}

void requireFinite(double v, const std::string& what) {
  if (!std::isfinite(v)) fail(what + " is not finite");
}

void requireFinite(const Eigen::Vector3d& v, const std::string& what) {
  if (!v.allFinite()) fail(what + " has a NaN or infinite coordinate");
}

void requirePoint(const Point3& p, const std::string& what) {
  requireFinite(p, what);
  if (p.cwiseAbs().maxCoeff() > kMaxCoordinate) {
    fail(what + " has a coordinate beyond +-" + formatRapidFixed(kMaxCoordinate, 0) +
         " m (the API is in metres, not millimetres)");
  }
}

void requireSpeed(double v, const std::string& what) {
  if (!std::isfinite(v) || v <= 0.0) {
    fail(what + " must be positive and finite (got " +
         (std::isfinite(v) ? formatRapidFixed(v, 6) : std::string("non-finite")) + " m/s)");
  }
  if (v < kMinSpeed) fail(what + " is below 1e-6 m/s (0.001 mm/s), the output resolution");
  if (v > kMaxSpeed) {
    fail(what + " " + formatRapidFixed(v, 3) +
         " m/s exceeds 7 m/s (the API is in m/s, not mm/s)");
  }
}

void requireNonNegative(double v, double max, const std::string& what, const std::string& unit) {
  if (!std::isfinite(v) || v < 0.0 || v > max) {
    fail(what + " must be in [0, " + formatRapidFixed(max, 0) + "] " + unit);
  }
}

// --- number formatting --------------------------------------------------------------------------
std::string formatScaledInteger(long long n, int decimals) {
  const bool negative = n < 0;
  unsigned long long a = negative ? 0ULL - static_cast<unsigned long long>(n)
                                  : static_cast<unsigned long long>(n);
  std::string digits;
  do {
    digits.insert(digits.begin(), static_cast<char>('0' + a % 10));
    a /= 10;
  } while (a > 0);
  if (decimals > 0) {
    while (digits.size() < static_cast<std::size_t>(decimals) + 1) digits.insert(0, "0");
    digits.insert(digits.size() - static_cast<std::size_t>(decimals), ".");
  }
  return (negative ? "-" : "") + digits;
}

std::string mm(double metres) { return formatRapidMillimetres(metres); }

std::string quaternionText(const Eigen::Quaterniond& q_in, const std::string& what) {
  Eigen::Vector4d c(q_in.w(), q_in.x(), q_in.y(), q_in.z());
  if (!c.allFinite() || c.norm() < 1e-9) fail(what + " is not a valid (non-zero) quaternion");
  c.normalize();
  return "[" + formatRapidFixed(c[0], 6) + "," + formatRapidFixed(c[1], 6) + "," +
         formatRapidFixed(c[2], 6) + "," + formatRapidFixed(c[3], 6) + "]";
}

std::string positionText(const Point3& p) {
  return "[" + mm(p.x()) + "," + mm(p.y()) + "," + mm(p.z()) + "]";
}

std::string frameText(const RapidFrame& f, const std::string& what) {
  requirePoint(f.position, what + " position");
  return "[" + positionText(f.position) + "," + quaternionText(f.orientation, what) + "]";
}

std::string boolText(bool b) { return b ? "TRUE" : "FALSE"; }

std::string padded(std::size_t n, std::size_t width) {
  std::string s = std::to_string(n);
  while (s.size() < width) s.insert(0, "0");
  return s;
}

// --- program model ------------------------------------------------------------------------------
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
  std::string kind;                        // "print" / "scan": header text
  std::vector<std::string> header;         // extra header comment lines
  std::vector<Move> moves;
  std::vector<std::pair<std::string, double>> speeds;  // name, m/s, in order of first use
  std::string switched_output;             // laser (print) or scan trigger (scan)
  std::string trig_on = "trLaserOn";
  std::string trig_off = "trLaserOff";
  double on_lag = 0.0;   // s
  double off_lag = 0.0;  // s
  std::vector<std::string> off_outputs;      // SetDO 0 at the start and end of main, in order
  std::vector<std::string> process_outputs;  // SetDO 1 after the approach
  double settle_time = 0.0;                  // s
  bool fine_point_switching = false;         // SetDO at fine points instead of triggers
  double fine_point_dwell = 0.0;             // s, WaitTime after switching on at a fine point
};

std::string speedNameFor(std::vector<std::pair<std::string, double>>& speeds,
                         std::map<long long, std::string>& by_value, double speed,
                         const std::string& base, bool numbered) {
  const long long key = std::llround(speed * 1e6);  // um/s
  auto it = by_value.find(key);
  if (it != by_value.end()) return it->second;
  const std::string name = numbered ? base + std::to_string(by_value.size() + 1) : base;
  by_value.emplace(key, name);
  speeds.emplace_back(name, speed);
  return name;
}

void validateCommon(const RapidCommonOptions& o) {
  requireIdentifier(o.module_name, "module_name");
  requireIdentifier(o.routine_prefix, "routine_prefix");
  // Generated names append "_M002" / "_0001" / "_G001": keep them within 32 characters.
  if (o.module_name.size() > kMaxIdentifierLength - 5) {
    fail("module_name '" + o.module_name + "' is longer than 27 characters (module names get _M002 etc.)");
  }
  if (o.routine_prefix.size() > kMaxIdentifierLength - 5) {
    fail("routine_prefix '" + o.routine_prefix + "' is longer than 27 characters (routines get _0001 etc.)");
  }
  requireIdentifier(o.tool.name, "tool.name");
  requireIdentifier(o.wobj.name, "wobj.name");
  requireIdentifier(o.zone, "zone");
  requireIdentifier(o.laser_output, "laser_output");
  if (!isPrintableAscii(o.comment)) fail("comment must be printable ASCII");
  rapidString(o.wobj.ufmec, "wobj.ufmec");
  requirePoint(o.tool.head_offset, "tool.head_offset");
  requireNonNegative(o.tool.standoff, kMaxCoordinate, "tool.standoff", "m");
  quaternionText(o.tool.orientation, "tool.orientation");
  if (!std::isfinite(o.tool.mass) || o.tool.mass <= 0.0) fail("tool.mass must be > 0 kg");
  requirePoint(o.tool.centre_of_gravity, "tool.centre_of_gravity");
  if (!o.tool.inertia.allFinite() || o.tool.inertia.minCoeff() < 0.0) {
    fail("tool.inertia must be finite and >= 0 kg m^2");
  }
  frameText(o.wobj.uframe, "wobj.uframe");
  frameText(o.wobj.oframe, "wobj.oframe");
  quaternionText(o.target.orientation, "target.orientation");
  for (int i = 0; i < 3; ++i) {
    if (o.target.conf[i] < -4 || o.target.conf[i] > 3) fail("target.conf cf1/cf4/cf6 must be in [-4, 3]");
  }
  if (o.target.conf[3] < 0 || o.target.conf[3] > 7) fail("target.conf cfx must be in [0, 7]");
  if (o.target.positioner_eax_a) requireFinite(*o.target.positioner_eax_a, "target.positioner_eax_a");
  if (o.target.positioner_eax_b) requireFinite(*o.target.positioner_eax_b, "target.positioner_eax_b");
  requireSpeed(o.travel_speed, "travel_speed");
  requireNonNegative(o.approach_height, kMaxCoordinate, "approach_height", "m");
  requireNonNegative(o.retract_height, kMaxCoordinate, "retract_height", "m");
  if (o.max_targets_per_routine < 1) fail("max_targets_per_routine must be >= 1");
  if (o.max_targets_per_module < o.max_targets_per_routine || o.max_targets_per_module < 2) {
    fail("max_targets_per_module must be >= max_targets_per_routine and >= 2");
  }
}

std::string eaxText(const std::optional<double>& rad) {
  if (!rad) return kUnusedAxis;
  return formatRapidFixed(*rad * (180.0 / kPi), 3);
}

std::string robtargetText(const Point3& p, const RapidTargetOptions& t) {
  return "[" + positionText(p) + "," + quaternionText(t.orientation, "target.orientation") + ",[" +
         std::to_string(t.conf[0]) + "," + std::to_string(t.conf[1]) + "," +
         std::to_string(t.conf[2]) + "," + std::to_string(t.conf[3]) + "],[" +
         eaxText(t.positioner_eax_a) + "," + eaxText(t.positioner_eax_b) + "," + kUnusedAxis +
         "," + kUnusedAxis + "," + kUnusedAxis + "," + kUnusedAxis + "]]";
}

std::string toolText(const RapidToolOptions& t) {
  const Eigen::Quaterniond q = t.orientation.normalized();
  const Point3 tcp = t.head_offset + t.standoff * (q * Eigen::Vector3d::UnitZ());
  RapidFrame tframe{tcp, q};
  return "[" + boolText(t.robhold) + "," + frameText(tframe, "tool frame") + ",[" +
         formatRapidFixed(t.mass, 3) + "," + positionText(t.centre_of_gravity) +
         ",[1.000000,0.000000,0.000000,0.000000]," + formatRapidFixed(t.inertia.x(), 6) + "," +
         formatRapidFixed(t.inertia.y(), 6) + "," + formatRapidFixed(t.inertia.z(), 6) + "]]";
}

std::string wobjText(const RapidWorkObjectOptions& w) {
  return "[" + boolText(w.robhold) + "," + boolText(w.ufprog) + "," +
         rapidString(w.ufmec, "wobj.ufmec") + "," + frameText(w.uframe, "wobj.uframe") + "," +
         frameText(w.oframe, "wobj.oframe") + "]";
}

std::string triggText(const std::string& name, bool at_start, double lag,
                      const std::string& output, int value) {
  // Distance 0 mm from the start (\Start) or from the end point of the TriggL movement.
  if (lag == 0.0) {
    return "TriggIO " + name + ", 0" + (at_start ? " \\Start" : "") + " \\DOp:=" + output + ", " +
           std::to_string(value) + ";";
  }
  return "TriggEquip " + name + ", 0" + (at_start ? " \\Start" : "") + ", " +
         formatRapidFixed(lag, 3) + " \\DOp:=" + output + ", " + std::to_string(value) + ";";
}

struct Routine {
  std::string name;
  std::size_t first = 0;  // move index range [first, last)
  std::size_t last = 0;
};

struct ModulePlan {
  std::string name;
  std::vector<std::size_t> routines;  // indices into the routine list
};

std::vector<RapidModule> emit(Program& prog) {
  const RapidCommonOptions& o = *prog.options;
  std::vector<Move>& moves = prog.moves;
  const std::size_t n = moves.size();
  if (n == 0) fail("nothing to move to");

  // Runs: a run ends where the next move is off or starts a new run.
  for (std::size_t i = 0; i < n; ++i) {
    moves[i].run_end = moves[i].on && (i + 1 == n || !moves[i + 1].on || moves[i + 1].run_start);
  }
  // Fine rule: the last move of the path and every move right before a switch-on.
  std::vector<bool> fine(n, false);
  for (std::size_t i = 0; i < n; ++i)
    fine[i] = (i + 1 == n) || moves[i + 1].run_start || (prog.fine_point_switching && moves[i].run_end);

  // Routines of at most L moves; modules of at most M robtargets (the first module also holds
  // the approach and retract targets).
  const std::size_t L = o.max_targets_per_routine;
  const std::size_t M = o.max_targets_per_module;
  std::vector<Routine> routines;
  const std::size_t routine_count = (n + L - 1) / L;
  const std::size_t width = std::max<std::size_t>(4, std::to_string(routine_count).size());
  for (std::size_t r = 0; r < routine_count; ++r) {
    Routine rt;
    rt.name = o.routine_prefix + "_" + padded(r + 1, width);
    requireIdentifier(rt.name, "generated routine name (from routine_prefix)");
    rt.first = r * L;
    rt.last = std::min(n, rt.first + L);
    routines.push_back(rt);
  }
  std::vector<ModulePlan> modules(1);
  modules[0].name = o.module_name;
  std::size_t used = 2;  // approach + retract
  for (std::size_t r = 0; r < routines.size(); ++r) {
    const std::size_t size = routines[r].last - routines[r].first;
    if (used + size > M) {
      modules.emplace_back();
      used = 0;
    }
    modules.back().routines.push_back(r);
    used += size;
  }
  const std::size_t mwidth = std::max<std::size_t>(3, std::to_string(modules.size()).size());
  for (std::size_t m = 1; m < modules.size(); ++m) {
    modules[m].name = o.module_name + "_M" + padded(m + 1, mwidth);
    requireIdentifier(modules[m].name, "generated module name (from module_name)");
  }
  // main calls at most L routines: beyond that, group routines (in the first module) do.
  std::vector<std::pair<std::string, std::vector<std::string>>> groups;
  if (routines.size() > L) {
    const std::size_t group_count = (routines.size() + L - 1) / L;
    if (group_count > L) {
      fail("path too long: " + std::to_string(n) + " moves need more than " +
           std::to_string(L) + "x" + std::to_string(L) + " routines; raise max_targets_per_routine");
    }
    const std::size_t gwidth = std::max<std::size_t>(3, std::to_string(group_count).size());
    for (std::size_t g = 0; g < group_count; ++g) {
      std::pair<std::string, std::vector<std::string>> grp;
      grp.first = o.routine_prefix + "_G" + padded(g + 1, gwidth);
      requireIdentifier(grp.first, "generated group routine name (from routine_prefix)");
      for (std::size_t r = g * L; r < std::min(routines.size(), (g + 1) * L); ++r) {
        grp.second.push_back(routines[r].name);
      }
      groups.push_back(grp);
    }
  }

  // Names: unique, case-insensitively (RAPID is case-insensitive).
  const std::string approach_name = "pLaamApproach";
  const std::string retract_name = "pLaamRetract";
  const std::size_t twidth = std::max<std::size_t>(6, std::to_string(n).size());
  auto targetName = [&](std::size_t i) { return "pT" + padded(i + 1, twidth); };
  {
    std::map<std::string, std::string> seen;
    auto claim = [&](const std::string& name, const std::string& what) {
      auto res = seen.emplace(upper(name), what);
      if (!res.second) fail("name clash: " + what + " and " + res.first->second + " are both '" + name + "'");
    };
    claim("main", "routine main");
    for (const auto& m : modules) claim(m.name, "module " + m.name);
    for (const auto& r : routines) claim(r.name, "routine " + r.name);
    for (const auto& g : groups) claim(g.first, "routine " + g.first);
    claim(o.tool.name, "tool.name");
    claim(o.wobj.name, "wobj.name");
    for (const auto& s : prog.speeds) claim(s.first, "speeddata " + s.first);
    claim(prog.trig_on, "triggdata " + prog.trig_on);
    claim(prog.trig_off, "triggdata " + prog.trig_off);
    claim(approach_name, "robtarget " + approach_name);
    claim(retract_name, "robtarget " + retract_name);
    for (const auto& s : prog.off_outputs) claim(s, "output " + s);
    if (upper(o.zone) != "FINE") claim(o.zone, "zone");
    // Generated targets are "pT" + digits; only a user name of that shape can clash.
    for (const std::string* user : {&o.tool.name, &o.wobj.name, &o.zone}) {
      const std::string u = upper(*user);
      if (u.size() > 2 && u.compare(0, 2, "PT") == 0 &&
          std::all_of(u.begin() + 2, u.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        fail("name clash: '" + *user + "' looks like a generated robtarget name (pT<digits>)");
      }
    }
    for (const auto& s : prog.off_outputs) {
      const std::string u = upper(s);
      if (u.size() > 2 && u.compare(0, 2, "PT") == 0 &&
          std::all_of(u.begin() + 2, u.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        fail("name clash: '" + s + "' looks like a generated robtarget name (pT<digits>)");
      }
    }
  }

  const std::string tool_wobj = o.tool.name + " \\WObj:=" + o.wobj.name + ";";
  const std::string travel_speed = "vLaamTravel";
  std::map<std::string, double> speed_value(prog.speeds.begin(), prog.speeds.end());
  const Point3 up = Point3::UnitZ();
  const Point3 approach = moves.front().target + o.approach_height * up;
  const Point3 retract = moves.back().target + o.retract_height * up;
  requirePoint(approach, "approach point");
  requirePoint(retract, "retract point");

  std::vector<RapidModule> result;
  for (std::size_t m = 0; m < modules.size(); ++m) {
    const ModulePlan& plan = modules[m];
    std::string text;
    text += "MODULE " + plan.name + "\n";
    if (m == 0) {
      appendComment(text, "  ", "laam_correction RAPID " + prog.kind +
                                     " program, generated; do not edit by hand.", "header");
      if (!o.comment.empty()) appendComment(text, "  ", o.comment, "comment");
      for (const auto& h : prog.header) appendComment(text, "  ", h, "header");
      appendComment(text, "  ", "Units: mm, mm/s, deg, kg; orientations [q1,q2,q3,q4] = [w,x,y,z].",
                    "header");
      if (modules.size() > 1) {
        std::string list;
        for (std::size_t k = 1; k < modules.size(); ++k) list += (k > 1 ? ", " : "") + modules[k].name;
        appendComment(text, "  ", "Modules: " + std::to_string(modules.size()) + ". Load all into "
                      "the same task before starting main (program file .pgf): " + list + ".", "header");
      }
    } else {
      appendComment(text, "  ", "laam_correction RAPID " + prog.kind + " program, module " +
                    std::to_string(m + 1) + " of " + std::to_string(modules.size()) +
                    "; generated. Routines called from main() in module " + modules[0].name + ".",
                    "header");
    }

    // Which speeds, triggdata and targets this module uses.
    std::vector<std::string> speeds_used;
    auto useSpeed = [&](const std::string& s) {
      if (std::find(speeds_used.begin(), speeds_used.end(), s) == speeds_used.end()) speeds_used.push_back(s);
    };
    bool uses_on = false, uses_off = false;
    if (m == 0) useSpeed(travel_speed);
    for (std::size_t r : plan.routines) {
      for (std::size_t i = routines[r].first; i < routines[r].last; ++i) {
        useSpeed(moves[i].speed);
        uses_on = uses_on || moves[i].run_start;
        uses_off = uses_off || moves[i].run_end;
      }
    }
    // Declare in the global order of first use.
    std::vector<std::string> ordered;
    for (const auto& s : prog.speeds) {
      if (std::find(speeds_used.begin(), speeds_used.end(), s.first) != speeds_used.end()) ordered.push_back(s.first);
    }

    if (m == 0) {
      appendComment(text, "  ", std::string(prog.kind == "print" ? "Laser head: TCP at the nozzle focus"
                                                                  : "Line scanner: TCP at the sensor TCP") +
                    ", stand-off " + mm(o.tool.standoff) + " mm along tool z.", "header");
      text += "  PERS tooldata " + o.tool.name + ":=" + toolText(o.tool) + ";\n";
      appendComment(text, "  ", "Work object on the positioner (ufprog FALSE: coordinated with ufmec).", "header");
      text += "  PERS wobjdata " + o.wobj.name + ":=" + wobjText(o.wobj) + ";\n";
    }
    for (const auto& s : ordered) {
      text += "  LOCAL CONST speeddata " + s + ":=[" + formatRapidFixed(speed_value[s] * 1000.0, 3) +
              kSpeedTail + ";\n";
    }
    if (uses_on && !prog.fine_point_switching) text += "  LOCAL VAR triggdata " + prog.trig_on + ";\n";
    if (uses_off && !prog.fine_point_switching) text += "  LOCAL VAR triggdata " + prog.trig_off + ";\n";
    if (m == 0) {
      text += "  LOCAL CONST robtarget " + approach_name + ":=" + robtargetText(approach, o.target) + ";\n";
      text += "  LOCAL CONST robtarget " + retract_name + ":=" + robtargetText(retract, o.target) + ";\n";
    }
    for (std::size_t r : plan.routines) {
      for (std::size_t i = routines[r].first; i < routines[r].last; ++i) {
        text += "  LOCAL CONST robtarget " + targetName(i) + ":=" + robtargetText(moves[i].target, o.target) + ";\n";
      }
    }

    if (m == 0) {
      text += "\n  PROC main()\n";
      appendComment(text, "    ", "Outputs off before any motion: a restart never begins with the laser on.", "main");
      for (const auto& s : prog.off_outputs) text += "    SetDO " + s + ", 0;\n";
      const std::string conf = o.conf_monitoring ? "\\On" : "\\Off";
      text += "    ConfJ " + conf + ";\n";
      text += "    ConfL " + conf + ";\n";
      text += "    MoveJ " + approach_name + ", " + travel_speed + ", fine, " + tool_wobj + "\n";
      for (const auto& s : prog.process_outputs) text += "    SetDO " + s + ", 1;\n";
      if (!prog.process_outputs.empty() && prog.settle_time > 0.0) {
        text += "    WaitTime " + formatRapidFixed(prog.settle_time, 3) + ";\n";
      }
      if (groups.empty()) {
        for (const auto& r : routines) text += "    " + r.name + ";\n";
      } else {
        for (const auto& g : groups) text += "    " + g.first + ";\n";
      }
      appendComment(text, "    ", "End of path: outputs off, then retract.", "main");
      for (const auto& s : prog.off_outputs) text += "    SetDO " + s + ", 0;\n";
      text += "    MoveL " + retract_name + ", " + travel_speed + ", fine, " + tool_wobj + "\n";
      text += "  ENDPROC\n";
      for (const auto& g : groups) {
        text += "\n  PROC " + g.first + "()\n";
        for (const auto& c : g.second) text += "    " + c + ";\n";
        text += "  ENDPROC\n";
      }
    }

    for (std::size_t r : plan.routines) {
      const Routine& rt = routines[r];
      text += "\n  PROC " + rt.name + "()\n";
      appendComment(text, "    ", "Moves " + std::to_string(rt.first + 1) + "-" + std::to_string(rt.last) +
                    " of " + std::to_string(n) + ".", "routine");
      bool r_on = false, r_off = false;
      for (std::size_t i = rt.first; i < rt.last; ++i) {
        r_on = r_on || moves[i].run_start;
        r_off = r_off || moves[i].run_end;
      }
      // Trigger set-up in every routine that uses it, so each routine is self-contained.
      if (r_on && !prog.fine_point_switching) text += "    " + triggText(prog.trig_on, true, prog.on_lag, prog.switched_output, 1) + "\n";
      if (r_off && !prog.fine_point_switching) text += "    " + triggText(prog.trig_off, false, prog.off_lag, prog.switched_output, 0) + "\n";
      for (std::size_t i = rt.first; i < rt.last; ++i) {
        const Move& mv = moves[i];
        if (!mv.comment.empty()) appendComment(text, "    ", mv.comment, "move comment");
        const std::string zone = fine[i] ? "fine" : o.zone;
        if (prog.fine_point_switching && mv.on) {
          // The previous move ended in a fine point: switch on at standstill, dwell, move; the
          // run's last move ends in a fine point, then switch off.
          if (mv.run_start) {
            text += "    SetDO " + prog.switched_output + ", 1;\n";
            if (prog.fine_point_dwell > 0.0) text += "    WaitTime " + formatRapidFixed(prog.fine_point_dwell, 3) + ";\n";
          }
          text += "    MoveL " + targetName(i) + ", " + mv.speed + ", " + zone + ", " + tool_wobj + "\n";
          if (mv.run_end) text += "    SetDO " + prog.switched_output + ", 0;\n";
        } else if (mv.on && (mv.run_start || mv.run_end)) {
          std::string trig = mv.run_start ? prog.trig_on : prog.trig_off;
          if (mv.run_start && mv.run_end) trig += " \\T2:=" + prog.trig_off;
          text += "    TriggL " + targetName(i) + ", " + mv.speed + ", " + trig + ", " + zone + ", " +
                  tool_wobj + "\n";
        } else {
          text += "    MoveL " + targetName(i) + ", " + mv.speed + ", " + zone + ", " + tool_wobj + "\n";
        }
      }
      text += "  ENDPROC\n";
    }
    text += "ENDMODULE\n";
    if (!std::all_of(text.begin(), text.end(), [](char c) {
          const unsigned char u = static_cast<unsigned char>(c);
          return u == '\n' || (u >= 0x20 && u <= 0x7E);
        })) {
      fail("internal error: generated text is not ASCII");
    }
    result.push_back({plan.name, std::move(text)});
  }
  return result;
}

void requireOutputs(const std::vector<std::string>& outputs) {
  std::set<std::string> seen;
  for (const auto& s : outputs) {
    requireIdentifier(s, "digital output");
    if (!seen.insert(upper(s)).second) fail("digital output '" + s + "' is listed twice");
  }
}

}  // namespace

// --- public helpers -----------------------------------------------------------------------------
bool isValidRapidIdentifier(const std::string& name) {
  if (name.empty() || name.size() > kMaxIdentifierLength) return false;
  auto letter = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); };
  auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (!letter(name[0])) return false;
  for (char c : name) {
    if (!letter(c) && !digit(c) && c != '_') return false;
  }
  return !isReservedWord(name);
}

std::string formatRapidFixed(double value, int decimals) {
  if (decimals < 0 || decimals > 9) fail("formatRapidFixed: decimals must be in [0, 9]");
  if (!std::isfinite(value)) fail("cannot format a non-finite number");
  double scale = 1.0;
  for (int i = 0; i < decimals; ++i) scale *= 10.0;
  const double scaled = value * scale;
  if (std::fabs(scaled) > 9.0e15) fail("number too large to format");
  return formatScaledInteger(std::llround(scaled), decimals);
}

std::string formatRapidMillimetres(double metres) {
  if (!std::isfinite(metres)) fail("cannot format a non-finite coordinate");
  const double um = metres * 1e6;  // one multiplication: 0.0125 m -> 12500 um
  if (std::fabs(um) > 9.0e15) fail("coordinate too large to format");
  return formatScaledInteger(std::llround(um), 3);
}

RapidScanOptions::RapidScanOptions() {
  module_name = "LAAM_SCAN";
  routine_prefix = "laamScan";
  tool.name = "tLaamScanner";
  tool.standoff = 0.0;  // calibrate the sensor TCP into head_offset
}

// --- print program ------------------------------------------------------------------------------
std::vector<RapidModule> generateRapidPrintProgram(const ToolPath& path,
                                                   const RapidPrintOptions& options) {
  if (path.segments.empty()) fail("tool path is empty");
  validateCommon(options);
  requireOutputs([&] {
    std::vector<std::string> all{options.laser_output};
    all.insert(all.end(), options.process_outputs.begin(), options.process_outputs.end());
    return all;
  }());
  if (!std::isfinite(options.laser_on_lag) || std::fabs(options.laser_on_lag) > kMaxLag) {
    fail("laser_on_lag must be finite and within +-1 s");
  }
  if (!std::isfinite(options.laser_off_lag) || std::fabs(options.laser_off_lag) > kMaxLag) {
    fail("laser_off_lag must be finite and within +-1 s");
  }
  requireNonNegative(options.process_settle_time, kMaxSettleTime, "process_settle_time", "s");
  requireNonNegative(options.fine_point_dwell, kMaxSettleTime, "fine_point_dwell", "s");
  const bool fine_points = options.laser_switching == RapidPrintOptions::LaserSwitching::FinePoints;
  if (fine_points && (options.laser_on_lag != 0.0 || options.laser_off_lag != 0.0)) {
    fail("laser_on_lag / laser_off_lag need laser_switching Trigger (SetDO at a fine point has no lag)");
  }

  Program prog;
  prog.options = &options;
  prog.kind = "print";
  prog.switched_output = options.laser_output;
  prog.trig_on = "trLaserOn";
  prog.trig_off = "trLaserOff";
  prog.on_lag = options.laser_on_lag;
  prog.off_lag = options.laser_off_lag;
  prog.off_outputs.push_back(options.laser_output);
  prog.off_outputs.insert(prog.off_outputs.end(), options.process_outputs.begin(),
                          options.process_outputs.end());
  prog.process_outputs = options.process_outputs;
  prog.settle_time = options.process_settle_time;
  prog.fine_point_switching = fine_points;
  prog.fine_point_dwell = options.fine_point_dwell;

  std::map<long long, std::string> print_speeds, travel_speeds;
  // vLaamTravel first so that it is declared first.
  prog.speeds.emplace_back("vLaamTravel", options.travel_speed);
  std::size_t on_count = 0, off_count = 0, dropped = 0, tracks = 0;
  double on_length = 0.0, off_length = 0.0;
  bool have_position = false;
  bool pending_break = false;  // a dropped zero-length laser-off segment separates two tracks
  Point3 position = Point3::Zero();
  for (std::size_t k = 0; k < path.segments.size(); ++k) {
    const ToolSegment& s = path.segments[k];
    const std::string where = "segment " + std::to_string(k);
    requirePoint(s.start, where + " start");
    requirePoint(s.end, where + " end");
    requireSpeed(s.speed, where + " speed");
    const double length = (s.end - s.start).norm();
    if (length < kMinMoveLength) {
      ++dropped;
      if (!s.laser_on) pending_break = true;
      continue;
    }
    (s.laser_on ? on_count : off_count) += 1;
    (s.laser_on ? on_length : off_length) += length;
    if (!have_position || (s.start - position).norm() >= kMinMoveLength) {
      Move travel;  // connect to the segment start, laser off
      travel.target = s.start;
      travel.speed = "vLaamTravel";
      prog.moves.push_back(travel);
      pending_break = false;
    }
    Move mv;
    mv.target = s.end;
    mv.on = s.laser_on;
    if (s.laser_on) {
      mv.speed = speedNameFor(prog.speeds, print_speeds, s.speed, "vLaamPrint", true);
      mv.run_start = prog.moves.empty() || !prog.moves.back().on || pending_break;
      if (mv.run_start) {
        ++tracks;
        mv.comment = "Track " + std::to_string(tracks) + ", layer " + std::to_string(s.layer) + ".";
      }
    } else {
      mv.speed = options.travel_uses_segment_speed
                     ? speedNameFor(prog.speeds, travel_speeds, s.speed, "vLaamTravel", true)
                     : std::string("vLaamTravel");
    }
    pending_break = false;
    prog.moves.push_back(mv);
    position = s.end;
    have_position = true;
  }
  if (prog.moves.empty()) fail("tool path has no segment longer than 1 um");
  prog.header.push_back("Segments: " + std::to_string(path.segments.size()) + " (laser on " +
                        std::to_string(on_count) + ", off " + std::to_string(off_count) +
                        ", dropped < 1 um " + std::to_string(dropped) + "); tracks: " +
                        std::to_string(tracks) + "; moves: " + std::to_string(prog.moves.size()) + ".");
  prog.header.push_back("Laser-on length " + mm(on_length) + " mm, travel length " + mm(off_length) +
                        " mm (segments only).");
  if (prog.fine_point_switching) {
    prog.header.push_back("Laser output " + options.laser_output + " switched by SetDO at fine points (dwell " +
                          formatRapidFixed(options.fine_point_dwell, 3) + " s after switching on).");
  } else {
    std::string laser = options.laser_on_lag == 0.0 && options.laser_off_lag == 0.0
                            ? "TriggIO"
                            : "TriggEquip (lag on " + formatRapidFixed(options.laser_on_lag, 3) +
                                  " s, off " + formatRapidFixed(options.laser_off_lag, 3) + " s)";
    prog.header.push_back("Laser output " + options.laser_output + " switched on path positions by " +
                          laser + " + TriggL.");
  }
  return emit(prog);
}

// --- scan program -------------------------------------------------------------------------------
std::vector<RapidModule> generateRapidScanProgram(const std::vector<ScanPass>& passes,
                                                  const RapidScanOptions& options) {
  if (passes.empty()) fail("scan pass list is empty");
  validateCommon(options);
  requireSpeed(options.scan_speed, "scan_speed");
  requireOutputs({options.laser_output, options.scan_trigger_output});

  Program prog;
  prog.options = &options;
  prog.kind = "scan";
  prog.switched_output = options.scan_trigger_output;
  prog.trig_on = "trScanOn";
  prog.trig_off = "trScanOff";
  prog.off_outputs = {options.laser_output, options.scan_trigger_output};
  prog.speeds.emplace_back("vLaamTravel", options.travel_speed);
  prog.speeds.emplace_back("vLaamScan", options.scan_speed);
  double length = 0.0;
  for (std::size_t k = 0; k < passes.size(); ++k) {
    const ScanPass& p = passes[k];
    const std::string where = "scan pass " + std::to_string(k);
    requirePoint(p.start, where + " start");
    requirePoint(p.end, where + " end");
    const double l = (p.end - p.start).norm();
    if (l < kMinMoveLength) fail(where + " is shorter than 1 um");
    length += l;
    if (prog.moves.empty() || (p.start - prog.moves.back().target).norm() >= kMinMoveLength) {
      Move travel;
      travel.target = p.start;
      travel.speed = "vLaamTravel";
      prog.moves.push_back(travel);
    }
    Move mv;
    mv.target = p.end;
    mv.on = true;
    mv.run_start = true;  // every pass is its own trigger window
    mv.speed = "vLaamScan";
    mv.comment = "Pass " + std::to_string(k + 1) + ".";
    prog.moves.push_back(mv);
  }
  prog.header.push_back("Passes: " + std::to_string(passes.size()) + ", scanned length " + mm(length) +
                        " mm; moves: " + std::to_string(prog.moves.size()) + ".");
  prog.header.push_back("Scan trigger " + options.scan_trigger_output + " is 1 during each pass "
                        "(TriggIO + TriggL); laser output " + options.laser_output +
                        " stays 0 throughout.");
  return emit(prog);
}

// --- program file -------------------------------------------------------------------------------
std::string makeRapidProgramFile(const std::vector<RapidModule>& modules) {
  if (modules.empty()) fail("no modules for the program file");
  std::string text = "<?xml version=\"1.0\" encoding=\"ISO-8859-1\" ?>\n<Program>\n";
  for (const auto& m : modules) {
    requireIdentifier(m.name, "module name");
    text += "\t<Module>" + m.name + ".mod</Module>\n";
  }
  text += "</Program>\n";
  return text;
}

std::vector<std::string> writeRapidProgram(const std::vector<RapidModule>& modules,
                                           const std::string& directory,
                                           const std::string& program_name) {
  requireIdentifier(program_name, "program_name");
  const std::string pgf = makeRapidProgramFile(modules);
  const std::string dir = directory.empty() ? std::string(".") : directory;
  std::vector<std::string> written;
  auto write = [&](const std::string& file, const std::string& text) {
    const std::string full = dir + "/" + file;
    std::ofstream out(full, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("RAPID writer: cannot open '" + full + "' for writing");
    out << text;
    out.close();
    if (!out) throw std::runtime_error("RAPID writer: failed writing '" + full + "'");
    written.push_back(full);
  };
  for (const auto& m : modules) write(m.name + ".mod", m.text);
  write(program_name + ".pgf", pgf);
  return written;
}

}  // namespace laam
