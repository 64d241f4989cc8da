// Tests of the RAPID writer: golden files plus checks of every documented rule on generated
// output (see docs/rapid.md). The rule checkers are run on deliberately broken text too, so a
// violation is shown to make them fail.
//
// Golden files: test/fixtures/rapid/. To regenerate after an intended change, run the test with
// LAAM_UPDATE_GOLDEN=1 and review the diff.
#include <gtest/gtest.h>

#include <clocale>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include "laam_correction/abb/rapid/rapid_writer.hpp"

#ifndef LAAM_TEST_FIXTURES_DIR
#error "LAAM_TEST_FIXTURES_DIR must be defined (path of test/fixtures)"
#endif

namespace {

using laam::Point3;
using laam::RapidModule;
using laam::ToolPath;
using laam::ToolSegment;

constexpr double kPi = 3.14159265358979323846;
const std::string kGoldenDir = std::string(LAAM_TEST_FIXTURES_DIR) + "/rapid";

ToolSegment seg(const Point3& a, const Point3& b, bool on, int layer = 0, double speed = 0.02) {
  ToolSegment s;
  s.start = a;
  s.end = b;
  s.laser_on = on;
  s.layer = layer;
  s.speed = speed;
  return s;
}

// Two 30 mm tracks at z = 12.5 mm joined by one 5 mm laser-off travel.
ToolPath twoTrackPath() {
  ToolPath p;
  p.segments.push_back(seg({0.0, 0.0, 0.0125}, {0.030, 0.0, 0.0125}, true));
  p.segments.push_back(seg({0.030, 0.0, 0.0125}, {0.030, 0.005, 0.0125}, false));
  p.segments.push_back(seg({0.030, 0.005, 0.0125}, {0.0, 0.005, 0.0125}, true));
  return p;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void expectGolden(const std::string& file, const std::string& text) {
  const std::string path = kGoldenDir + "/" + file;
  const char* update = std::getenv("LAAM_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    std::filesystem::create_directories(kGoldenDir);
    std::ofstream(path, std::ios::binary) << text;
  }
  std::ifstream probe(path);
  ASSERT_TRUE(probe.good()) << "missing golden file " << path
                            << " (run with LAAM_UPDATE_GOLDEN=1 to create it)";
  const std::string golden = readFile(path);
  EXPECT_EQ(golden, text) << "generated text differs from " << path;
}

// --- rule checkers: each returns the list of violations ------------------------------------------

std::vector<std::string> asciiViolations(const std::string& text) {
  std::vector<std::string> v;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (!(c == '\n' || (c >= 0x20 && c <= 0x7E))) v.push_back("byte " + std::to_string(c) + " at " + std::to_string(i));
  }
  return v;
}

// Lexes RAPID text (outside comments): identifiers and string literals.
struct Lexed {
  std::vector<std::string> identifiers;
  std::vector<std::string> strings;  // unescaped values
  std::vector<std::string> errors;
};

Lexed lex(const std::string& text) {
  Lexed out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::size_t i = 0;
    while (i < line.size()) {
      const char c = line[i];
      if (c == '!') break;  // comment to end of line
      if (c == '"') {
        std::string value;
        ++i;
        bool closed = false;
        while (i < line.size()) {
          if (line[i] == '"' && i + 1 < line.size() && line[i + 1] == '"') {
            value += '"';
            i += 2;
          } else if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '\\') {
            value += '\\';
            i += 2;
          } else if (line[i] == '"') {
            ++i;
            closed = true;
            break;
          } else {
            value += line[i++];
          }
        }
        if (!closed) out.errors.push_back("unterminated string in: " + line);
        out.strings.push_back(value);
      } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        std::size_t j = i;
        while (j < line.size() && (std::isalnum(static_cast<unsigned char>(line[j])) || line[j] == '_')) ++j;
        out.identifiers.push_back(line.substr(i, j - i));
        i = j;
      } else if (std::isdigit(static_cast<unsigned char>(c))) {
        std::size_t j = i;
        while (j < line.size() && (std::isdigit(static_cast<unsigned char>(line[j])) || line[j] == '.')) ++j;
        if (j < line.size() && (line[j] == 'E' || line[j] == 'e')) {
          ++j;
          if (j < line.size() && (line[j] == '+' || line[j] == '-')) ++j;
          while (j < line.size() && std::isdigit(static_cast<unsigned char>(line[j]))) ++j;
        }
        i = j;
      } else {
        ++i;
      }
    }
  }
  return out;
}

std::vector<std::string> identifierViolations(const std::string& text) {
  Lexed l = lex(text);
  std::vector<std::string> v = l.errors;
  for (const auto& id : l.identifiers) {
    if (id.size() > 32) v.push_back("identifier longer than 32: " + id);
    if (!std::isalpha(static_cast<unsigned char>(id[0]))) v.push_back("identifier not starting with a letter: " + id);
  }
  return v;
}

std::vector<std::string> stringViolations(const std::string& text) {
  Lexed l = lex(text);
  std::vector<std::string> v = l.errors;
  for (const auto& s : l.strings) {
    if (s.size() > 80) v.push_back("string longer than 80: " + s.substr(0, 20) + "...");
  }
  return v;
}

// MODULE first, ENDMODULE last, PROC/ENDPROC balanced, no declaration after the first PROC.
std::vector<std::string> structureViolations(const std::string& text) {
  std::vector<std::string> v;
  static const std::regex decl(R"(^\s*(LOCAL\s+)?(VAR|PERS|CONST)\s)");
  static const std::regex proc(R"(^\s*(LOCAL\s+)?PROC\s+\w+\(\)\s*$)");
  static const std::regex endproc(R"(^\s*ENDPROC\s*$)");
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  if (lines.empty() || lines.front().rfind("MODULE ", 0) != 0) v.push_back("first line is not MODULE");
  if (lines.empty() || lines.back() != "ENDMODULE") v.push_back("last line is not ENDMODULE");
  bool seen_proc = false, in_proc = false;
  for (const auto& l : lines) {
    if (std::regex_search(l, proc)) {
      if (in_proc) v.push_back("nested PROC: " + l);
      seen_proc = in_proc = true;
    } else if (std::regex_search(l, endproc)) {
      if (!in_proc) v.push_back("ENDPROC without PROC");
      in_proc = false;
    } else if (std::regex_search(l, decl) && seen_proc) {
      v.push_back("declaration after the first PROC: " + l);
    }
  }
  if (in_proc) v.push_back("PROC without ENDPROC");
  return v;
}

// Generated comments are wrapped to at most 80 characters per line.
std::vector<std::string> commentWidthViolations(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find('!') != std::string::npos && line.size() > 80) v.push_back("comment line longer than 80: " + line);
  }
  return v;
}

std::vector<std::string> allStaticViolations(const std::vector<RapidModule>& modules) {
  std::vector<std::string> all;
  for (const auto& m : modules) {
    for (const auto& e : commentWidthViolations(m.text)) all.push_back(m.name + ": " + e);
    for (auto f : {asciiViolations, identifierViolations, stringViolations, structureViolations}) {
      for (const auto& e : f(m.text)) all.push_back(m.name + ": " + e);
    }
    if (m.text.rfind("MODULE " + m.name + "\n", 0) != 0) all.push_back(m.name + ": MODULE line does not match the name");
  }
  return all;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& e : v) s += e + "\n";
  return s;
}

// --- a small RAPID interpreter for the generated subset ---------------------------------------
// Executes main() across all modules, resolving LOCAL data within their module, and records
// every move with the output values in force while the robot travels it.
struct ExecMove {
  std::string instruction;  // MoveJ / MoveL / TriggL
  std::string target;       // robtarget name
  std::string xyz;          // "x,y,z" text in mm
  std::string zone;
  double speed_mm_s = 0.0;
  bool switch_on = false;  // a \Start trigger sets an output to 1 at the start of this move
  std::map<std::string, int> outputs;  // during the move
};

struct Execution {
  std::vector<ExecMove> moves;
  std::map<std::string, int> outputs;                 // at the end
  std::map<std::string, int> outputs_at_first_move;   // before the first move starts
  std::vector<std::string> errors;
  std::map<std::string, std::size_t> moves_per_routine;
  std::map<std::string, std::size_t> calls_per_routine;
  std::map<std::string, std::size_t> targets_per_module;
  std::vector<std::string> routine_order;  // track routines in call order
};

struct Trigg {
  bool start = false;
  std::string output;
  int value = 0;
};

struct Interp {
  struct Routine {
    std::string module;
    std::vector<std::string> body;
  };
  std::map<std::string, Routine> routines;
  std::map<std::pair<std::string, std::string>, std::string> targets;  // (module, name) -> xyz
  std::map<std::pair<std::string, std::string>, double> speeds;        // (module, name) -> mm/s
  std::set<std::pair<std::string, std::string>> triggdecl;             // (module, name)
  std::set<std::string> globals;                                       // tool, wobj
  std::map<std::pair<std::string, std::string>, Trigg> trigg;
  Execution ex;
  bool moved = false;

  explicit Interp(const std::vector<RapidModule>& modules) {
    static const std::regex rt(R"(^\s*LOCAL CONST robtarget (\w+):=\[\[([^\]]*)\])");
    static const std::regex sp(R"(^\s*LOCAL CONST speeddata (\w+):=\[([-0-9.]+),)");
    static const std::regex tg(R"(^\s*LOCAL VAR triggdata (\w+);)");
    static const std::regex pers(R"(^\s*PERS (tooldata|wobjdata) (\w+):=)");
    static const std::regex proc(R"(^\s*PROC (\w+)\(\)\s*$)");
    for (const auto& m : modules) {
      std::istringstream in(m.text);
      std::string line, current;
      std::smatch mt;
      while (std::getline(in, line)) {
        if (std::regex_search(line, mt, rt)) {
          targets[{m.name, mt[1]}] = mt[2];
          ex.targets_per_module[m.name]++;
        } else if (std::regex_search(line, mt, sp)) {
          speeds[{m.name, mt[1]}] = std::stod(mt[2]);
        } else if (std::regex_search(line, mt, tg)) {
          triggdecl.insert({m.name, mt[1]});
        } else if (std::regex_search(line, mt, pers)) {
          globals.insert(mt[2]);
        } else if (std::regex_search(line, mt, proc)) {
          current = mt[1];
          if (routines.count(current)) ex.errors.push_back("routine defined twice: " + current);
          routines[current].module = m.name;
        } else if (line == "  ENDPROC") {
          current.clear();
        } else if (!current.empty()) {
          std::string s = line.substr(line.find_first_not_of(' '));
          if (!s.empty() && s[0] != '!') routines[current].body.push_back(s);
        }
      }
    }
  }

  void setOutput(const std::string& s, int v) { ex.outputs[s] = v; }

  void run(const std::string& name, int depth) {
    if (depth > 4) {
      ex.errors.push_back("call depth exceeded");
      return;
    }
    auto it = routines.find(name);
    if (it == routines.end()) {
      ex.errors.push_back("call of undefined routine " + name);
      return;
    }
    const std::string mod = it->second.module;
    static const std::regex setdo(R"(^SetDO (\w+), ([01]);$)");
    static const std::regex trio(R"(^TriggIO (\w+), 0( \\Start)? \\DOp:=(\w+), ([01]);$)");
    static const std::regex treq(R"(^TriggEquip (\w+), 0( \\Start)?, -?[0-9]+\.[0-9]{3} \\DOp:=(\w+), ([01]);$)");
    static const std::regex trl(R"(^TriggL (\w+), (\w+), (\w+)( \\T2:=(\w+))?, (\w+), (\w+) \\WObj:=(\w+);$)");
    static const std::regex mv(R"(^(MoveL|MoveJ) (\w+), (\w+), (\w+), (\w+) \\WObj:=(\w+);$)");
    static const std::regex call(R"(^(\w+);$)");
    static const std::regex other(R"(^(ConfJ|ConfL) \\(On|Off);$|^WaitTime [0-9]+\.[0-9]{3};$)");
    for (const auto& line : it->second.body) {
      std::smatch m;
      if (std::regex_match(line, m, setdo)) {
        setOutput(m[1], std::stoi(m[2]));
      } else if (std::regex_match(line, m, trio) || std::regex_match(line, m, treq)) {
        if (!triggdecl.count({mod, m[1]})) ex.errors.push_back("triggdata not declared in module: " + std::string(m[1]));
        trigg[{mod, m[1]}] = Trigg{m[2].matched, m[3], std::stoi(m[4])};
      } else if (std::regex_match(line, m, trl)) {
        std::vector<std::string> names{m[3]};
        if (m[4].matched) names.push_back(m[5]);
        std::vector<Trigg> ts;
        for (const auto& n : names) {
          auto t = trigg.find({mod, n});
          if (t == trigg.end()) {
            ex.errors.push_back("TriggL uses triggdata not set up in this module yet: " + n);
          } else {
            ts.push_back(t->second);
          }
        }
        for (const auto& t : ts) {
          if (t.start) setOutput(t.output, t.value);
        }
        record("TriggL", mod, m[1], m[2], m[6], m[7], m[8], name);
        for (const auto& t : ts) ex.moves.back().switch_on = ex.moves.back().switch_on || (t.start && t.value == 1);
        for (const auto& t : ts) {
          if (!t.start) setOutput(t.output, t.value);
        }
      } else if (std::regex_match(line, m, mv)) {
        record(m[1], mod, m[2], m[3], m[4], m[5], m[6], name);
      } else if (std::regex_match(line, m, call)) {
        ex.calls_per_routine[name]++;
        run(m[1], depth + 1);
      } else if (std::regex_match(line, m, other)) {
        // no effect on the checked state
      } else {
        ex.errors.push_back("unknown instruction in " + name + ": " + line);
      }
    }
  }

  void record(const std::string& instr, const std::string& mod, const std::string& target,
              const std::string& speed, const std::string& zone, const std::string& tool,
              const std::string& wobj, const std::string& routine) {
    if (!moved) {
      ex.outputs_at_first_move = ex.outputs;
      moved = true;
    }
    ExecMove e;
    e.instruction = instr;
    e.target = target;
    auto t = targets.find({mod, target});
    if (t == targets.end()) ex.errors.push_back("robtarget not declared in module " + mod + ": " + target);
    else e.xyz = t->second;
    auto s = speeds.find({mod, speed});
    if (s == speeds.end()) ex.errors.push_back("speeddata not declared in module " + mod + ": " + speed);
    else e.speed_mm_s = s->second;
    if (!globals.count(tool)) ex.errors.push_back("tool not declared: " + tool);
    if (!globals.count(wobj)) ex.errors.push_back("wobj not declared: " + wobj);
    e.zone = zone;
    e.outputs = ex.outputs;
    ex.moves.push_back(e);
    ex.moves_per_routine[routine]++;
    if (routine != "main" && (ex.routine_order.empty() || ex.routine_order.back() != routine)) {
      ex.routine_order.push_back(routine);
    }
  }
};

Execution execute(const std::vector<RapidModule>& modules) {
  Interp in(modules);
  in.run("main", 0);
  return in.ex;
}

std::string xyzText(const Point3& p) {
  return laam::formatRapidMillimetres(p.x()) + "," + laam::formatRapidMillimetres(p.y()) + "," +
         laam::formatRapidMillimetres(p.z());
}

// The moves the documented rules say a path becomes: a laser-off move to every segment start that
// does not continue from the previous end, then the segment itself.
struct Expected {
  std::string xyz;
  bool on;
};
std::vector<Expected> expectedMoves(const ToolPath& path) {
  std::vector<Expected> out;
  bool have = false;
  Point3 pos = Point3::Zero();
  for (const auto& s : path.segments) {
    if ((s.end - s.start).norm() < 1e-6) continue;
    if (!have || (s.start - pos).norm() >= 1e-6) out.push_back({xyzText(s.start), false});
    out.push_back({xyzText(s.end), s.laser_on});
    pos = s.end;
    have = true;
  }
  return out;
}

// Checks that the executed path matches the tool path, move by move, with the laser output 1
// during exactly the laser-on segments, approach first and retract last.
void expectExecutesPath(const Execution& ex, const ToolPath& path, const std::string& laser) {
  ASSERT_TRUE(ex.errors.empty()) << join(ex.errors);
  const auto expected = expectedMoves(path);
  ASSERT_EQ(ex.moves.size(), expected.size() + 2);  // + approach + retract
  EXPECT_EQ(ex.moves.front().instruction, "MoveJ");
  EXPECT_EQ(ex.moves.front().target, "pLaamApproach");
  EXPECT_EQ(ex.moves.back().target, "pLaamRetract");
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const ExecMove& m = ex.moves[i + 1];
    ASSERT_EQ(m.xyz, expected[i].xyz) << "move " << i;
    ASSERT_EQ(m.outputs.count(laser), 1u) << "move " << i;
    ASSERT_EQ(m.outputs.at(laser), expected[i].on ? 1 : 0) << "laser state wrong on move " << i;
  }
  EXPECT_EQ(ex.moves.front().outputs.at(laser), 0);
  EXPECT_EQ(ex.moves.back().outputs.at(laser), 0);
  ASSERT_EQ(ex.outputs_at_first_move.count(laser), 1u) << "laser not set before the first move";
  EXPECT_EQ(ex.outputs_at_first_move.at(laser), 0);
  EXPECT_EQ(ex.outputs.at(laser), 0) << "program does not end with the laser off";
}

// Fine rule: fine on the approach, the retract, the last path move and every move that is
// followed by a switch-on; the configured zone everywhere else. Independently of how the
// switch-on is coded: every move after which the output goes from 0 to 1 is fine.
void expectFineRule(const Execution& ex, const std::string& output, const std::string& zone) {
  const std::size_t n = ex.moves.size();
  for (std::size_t i = 0; i < n; ++i) {
    const bool expect_fine = i == 0 || i + 2 >= n || ex.moves[i + 1].switch_on;
    EXPECT_EQ(ex.moves[i].zone, expect_fine ? std::string("fine") : zone)
        << "move " << i << " " << ex.moves[i].target;
    if (i + 1 < n && ex.moves[i].outputs.at(output) == 0 && ex.moves[i + 1].outputs.at(output) == 1) {
      EXPECT_EQ(ex.moves[i].zone, "fine") << "not fine before switch-on: move " << i;
    }
  }
}

std::size_t countOccurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// A long path: 5000 segments, runs of two laser-on segments and one travel, a jump every 7th
// segment (so connecting moves are inserted), several layers and sub-millimetre coordinates.
ToolPath longPath(std::size_t count) {
  ToolPath p;
  Point3 pos(0.0101, -0.0203, 0.0005);
  for (std::size_t k = 0; k < count; ++k) {
    if (k % 7 == 6) pos += Point3(0.0, 0.0007, 0.0);
    const double dx = (k % 2 ? -1.0 : 1.0) * (0.01 + 1e-6 * static_cast<double>(k % 13));
    Point3 next = pos + Point3(dx, 0.0003, 0.0);
    next.z() = 0.0005 + 0.0005 * static_cast<double>(k / 1000);
    p.segments.push_back(seg(pos, next, k % 3 != 2, static_cast<int>(k / 1000)));
    pos = next;
  }
  return p;
}

laam::RapidPrintOptions optionsVariant() {
  laam::RapidPrintOptions o;
  o.module_name = "LAAM_OPT";
  o.routine_prefix = "optTrack";
  o.comment = "Golden test: TriggEquip lags, powder and gas outputs, positioner at 30/-90 deg, "
              "split into two modules.";
  o.laser_on_lag = 0.04;
  o.laser_off_lag = 0.015;
  o.process_outputs = {"doPowderOn", "doGasOn"};
  o.process_settle_time = 2.5;
  o.target.positioner_eax_a = 30.0 * kPi / 180.0;
  o.target.positioner_eax_b = -kPi / 2.0;
  o.target.conf = {-1, 0, 1, 1};
  o.tool.mass = 12.5;
  o.tool.head_offset = Point3(0.0, -0.1, 0.35);
  o.wobj.uframe.position = Point3(1.0, 0.5, 0.25);
  o.zone = "z5";
  o.max_targets_per_routine = 2;
  o.max_targets_per_module = 5;
  return o;
}

ToolPath optionsPath() {
  ToolPath p = twoTrackPath();
  // second layer at a different speed, continuing from the first layer's end
  p.segments.push_back(seg({0.0, 0.005, 0.0125}, {0.0, 0.005, 0.0135}, false, 1));
  p.segments.push_back(seg({0.0, 0.005, 0.0135}, {0.030, 0.005, 0.0135}, true, 1, 0.025));
  return p;
}

}  // namespace

// --- golden files ---------------------------------------------------------------------------------

TEST(RapidWriterGolden, TwoTracksDefaultOptions) {
  const auto modules = laam::generateRapidPrintProgram(twoTrackPath());
  ASSERT_EQ(modules.size(), 1u);
  EXPECT_EQ(modules[0].name, "LAAM_PRINT");
  expectGolden("print_two_tracks.mod", modules[0].text);
}

TEST(RapidWriterGolden, OptionsSplitOverModules) {
  const auto modules = laam::generateRapidPrintProgram(optionsPath(), optionsVariant());
  ASSERT_EQ(modules.size(), 2u);
  EXPECT_EQ(modules[0].name, "LAAM_OPT");
  EXPECT_EQ(modules[1].name, "LAAM_OPT_M002");
  for (const auto& m : modules) expectGolden("print_options_" + m.name + ".mod", m.text);
  expectGolden("print_options.pgf", laam::makeRapidProgramFile(modules));
}

TEST(RapidWriterGolden, ScanTwoPasses) {
  std::vector<laam::ScanPass> passes{{{0.0, -0.01, 0.1}, {0.03, -0.01, 0.1}},
                                     {{0.03, 0.01, 0.1}, {0.0, 0.01, 0.1}}};
  const auto modules = laam::generateRapidScanProgram(passes);
  ASSERT_EQ(modules.size(), 1u);
  EXPECT_EQ(modules[0].name, "LAAM_SCAN");
  expectGolden("scan_two_passes.mod", modules[0].text);
}

// --- the rule checkers can fail -----------------------------------------------------------------

TEST(RapidWriterCheckers, DetectViolations) {
  const std::string good = "MODULE M\n  VAR num a;\n\n  PROC main()\n    a:=1;\n  ENDPROC\nENDMODULE\n";
  EXPECT_TRUE(asciiViolations(good).empty());
  EXPECT_TRUE(identifierViolations(good).empty());
  EXPECT_TRUE(stringViolations(good).empty());
  EXPECT_TRUE(structureViolations(good).empty());

  EXPECT_FALSE(asciiViolations("MODULE M\n  ! caf\xC3\xA9\nENDMODULE\n").empty());
  EXPECT_FALSE(identifierViolations("  VAR num abcdefghijabcdefghijabcdefghijabc;\n").empty());
  EXPECT_TRUE(identifierViolations("  ! abcdefghijabcdefghijabcdefghijabc in a comment\n").empty());
  EXPECT_TRUE(identifierViolations("  x:=9E+09;\n").empty());
  EXPECT_FALSE(stringViolations("  s:=\"" + std::string(81, 'a') + "\";\n").empty());
  EXPECT_TRUE(stringViolations("  s:=\"" + std::string(80, 'a') + "\";\n").empty());
  EXPECT_FALSE(structureViolations("MODULE M\n  PROC main()\n  ENDPROC\n  VAR num a;\nENDMODULE\n").empty());
  EXPECT_FALSE(structureViolations("MODULE M\n  PROC main()\nENDMODULE\n").empty());
  EXPECT_FALSE(commentWidthViolations("  ! " + std::string(77, 'c') + "\n").empty());

  // Laser left on at the end / on during a travel: the interpreter-based checks see it.
  const std::string bad =
      "MODULE M\n  PERS tooldata t:=[];\n  PERS wobjdata w:=[];\n"
      "  LOCAL CONST speeddata v:=[20.000,500.000,5000.000,1000.000];\n"
      "  LOCAL CONST robtarget pLaamApproach:=[[0.000,0.000,10.000],[]];\n"
      "  LOCAL CONST robtarget pA:=[[0.000,0.000,0.000],[]];\n"
      "  LOCAL CONST robtarget pB:=[[1.000,0.000,0.000],[]];\n"
      "  LOCAL CONST robtarget pLaamRetract:=[[1.000,0.000,10.000],[]];\n"
      "  PROC main()\n    SetDO doLaserOn, 0;\n    MoveJ pLaamApproach, v, fine, t \\WObj:=w;\n"
      "    MoveL pA, v, fine, t \\WObj:=w;\n    SetDO doLaserOn, 1;\n    MoveL pB, v, fine, t \\WObj:=w;\n"
      "    MoveL pLaamRetract, v, fine, t \\WObj:=w;\n  ENDPROC\nENDMODULE\n";
  Execution ex = execute({{"M", bad}});
  ASSERT_TRUE(ex.errors.empty()) << join(ex.errors);
  EXPECT_EQ(ex.outputs.at("doLaserOn"), 1);  // what expectExecutesPath rejects
  EXPECT_EQ(ex.moves.back().outputs.at("doLaserOn"), 1);
}

// --- rules on generated output ------------------------------------------------------------------

TEST(RapidWriterRules, StaticRulesHoldOnAllVariants) {
  std::vector<std::vector<RapidModule>> variants;
  variants.push_back(laam::generateRapidPrintProgram(twoTrackPath()));
  variants.push_back(laam::generateRapidPrintProgram(optionsPath(), optionsVariant()));
  variants.push_back(laam::generateRapidPrintProgram(longPath(5000)));
  variants.push_back(laam::generateRapidScanProgram({{{0, 0, 0.1}, {0.05, 0, 0.1}}}));
  laam::RapidPrintOptions wrap;
  wrap.comment = std::string(76, 'a') + " " + std::string(75, 'b') + " c " + std::string(200, 'd');
  variants.push_back(laam::generateRapidPrintProgram(twoTrackPath(), wrap));
  for (const auto& v : variants) {
    const auto violations = allStaticViolations(v);
    EXPECT_TRUE(violations.empty()) << join(violations);
  }
}

TEST(RapidWriterRules, LaserSwitchesOnlyByTriggersAroundLaserOnSegments) {
  const ToolPath path = twoTrackPath();
  const auto modules = laam::generateRapidPrintProgram(path);
  const Execution ex = execute(modules);
  expectExecutesPath(ex, path, "doLaserOn");
  // The laser is never switched on by SetDO, only at path positions.
  EXPECT_EQ(countOccurrences(modules[0].text, "SetDO doLaserOn, 1"), 0u);
  // Single-segment tracks: every laser-on move is a TriggL switching on at its start.
  for (const auto& m : ex.moves) {
    if (m.outputs.at("doLaserOn") == 1) {
      EXPECT_EQ(m.instruction, "TriggL") << m.target;
      EXPECT_TRUE(m.switch_on) << m.target;
    }
  }
  // The first instruction of main sets the laser 0; its last laser instruction sets it 0.
  std::istringstream in(modules[0].text);
  std::string line;
  std::vector<std::string> main_body;
  bool in_main = false;
  while (std::getline(in, line)) {
    if (line == "  PROC main()") {
      in_main = true;
    } else if (line == "  ENDPROC") {
      in_main = false;
    } else if (in_main && line.find('!') == std::string::npos) {
      main_body.push_back(line);
    }
  }
  ASSERT_FALSE(main_body.empty());
  EXPECT_EQ(main_body.front(), "    SetDO doLaserOn, 0;");
  std::string last_laser;
  for (const auto& l : main_body) {
    if (l.find("doLaserOn") != std::string::npos) last_laser = l;
  }
  EXPECT_EQ(last_laser, "    SetDO doLaserOn, 0;");
}

TEST(RapidWriterRules, TriggEquipAndProcessOutputs) {
  const ToolPath path = optionsPath();
  const auto opts = optionsVariant();
  const auto modules = laam::generateRapidPrintProgram(path, opts);
  const Execution ex = execute(modules);
  expectExecutesPath(ex, path, "doLaserOn");
  std::string all;
  for (const auto& m : modules) all += m.text;
  EXPECT_EQ(countOccurrences(all, "TriggIO"), 0u);
  EXPECT_GT(countOccurrences(all, "TriggEquip trLaserOn, 0 \\Start, 0.040 \\DOp:=doLaserOn, 1;"), 0u);
  EXPECT_GT(countOccurrences(all, "TriggEquip trLaserOff, 0, 0.015 \\DOp:=doLaserOn, 0;"), 0u);
  // Powder and gas: off before the first move, on during the path, off at the end.
  for (const std::string s : {"doPowderOn", "doGasOn"}) {
    EXPECT_EQ(ex.outputs_at_first_move.at(s), 0) << s;
    for (std::size_t i = 1; i + 1 < ex.moves.size(); ++i) EXPECT_EQ(ex.moves[i].outputs.at(s), 1) << s;
    EXPECT_EQ(ex.outputs.at(s), 0) << s;
  }
  EXPECT_NE(all.find("WaitTime 2.500;"), std::string::npos);
  // Positioner angles in degrees, unused axes 9E+09, confdata as given.
  EXPECT_NE(all.find("[-1,0,1,1],[30.000,-90.000,9E+09,9E+09,9E+09,9E+09]]"), std::string::npos);
  // Speeds from the segments: 20 and 25 mm/s while printing, travel 50 mm/s.
  for (const auto& m : ex.moves) {
    if (m.outputs.at("doLaserOn") == 1) {
      EXPECT_TRUE(m.speed_mm_s == 20.0 || m.speed_mm_s == 25.0) << m.target << " " << m.speed_mm_s;
    } else {
      EXPECT_EQ(m.speed_mm_s, 50.0) << m.target;
    }
  }
  EXPECT_EQ(ex.moves[ex.moves.size() - 2].speed_mm_s, 25.0);
}

TEST(RapidWriterRules, FinePointSwitchingStopsAtBothTrackEndsWithTheLaserOn) {
  const ToolPath path = twoTrackPath();
  laam::RapidPrintOptions o;
  o.laser_switching = laam::RapidPrintOptions::LaserSwitching::FinePoints;
  o.fine_point_dwell = 0.025;
  const auto modules = laam::generateRapidPrintProgram(path, o);
  EXPECT_TRUE(allStaticViolations(modules).empty()) << join(allStaticViolations(modules));
  const Execution ex = execute(modules);
  ASSERT_TRUE(ex.errors.empty()) << join(ex.errors);
  expectExecutesPath(ex, path, "doLaserOn");
  const std::string& t = modules[0].text;
  EXPECT_EQ(countOccurrences(t, "TriggL"), 0u);
  EXPECT_EQ(countOccurrences(t, "triggdata"), 0u);
  EXPECT_EQ(countOccurrences(t, "SetDO doLaserOn, 1;\n    WaitTime 0.025;\n    MoveL"), 2u) << t;
  // Every laser-on move starts after a fine point and ends in one.
  for (std::size_t i = 1; i < ex.moves.size(); ++i)
    if (ex.moves[i].outputs.at("doLaserOn") == 1) {
      EXPECT_EQ(ex.moves[i - 1].zone, "fine") << ex.moves[i].target;
      EXPECT_EQ(ex.moves[i].zone, "fine") << ex.moves[i].target;
    }
  EXPECT_EQ(ex.outputs.at("doLaserOn"), 0);
  // Lags belong to triggers.
  o.laser_on_lag = 0.01;
  EXPECT_THROW(laam::generateRapidPrintProgram(path, o), std::invalid_argument);
  o.laser_on_lag = 0.0;
  o.fine_point_dwell = -1.0;
  EXPECT_THROW(laam::generateRapidPrintProgram(path, o), std::invalid_argument);
}

TEST(RapidWriterRules, TravelSegmentSpeedOption) {
  ToolPath p = twoTrackPath();
  p.segments[1].speed = 0.03;
  laam::RapidPrintOptions o;
  Execution ex = execute(laam::generateRapidPrintProgram(p, o));
  ASSERT_TRUE(ex.errors.empty()) << join(ex.errors);
  EXPECT_EQ(ex.moves[3].speed_mm_s, 50.0);  // default: travel at travel_speed
  o.travel_uses_segment_speed = true;
  ex = execute(laam::generateRapidPrintProgram(p, o));
  ASSERT_TRUE(ex.errors.empty()) << join(ex.errors);
  EXPECT_EQ(ex.moves[3].speed_mm_s, 30.0);  // the travel segment's own speed
  EXPECT_EQ(ex.moves[1].speed_mm_s, 50.0);  // inserted move to the path start
  EXPECT_EQ(ex.moves[2].speed_mm_s, 20.0);
}

TEST(RapidWriterRules, FineAndZoneRule) {
  const auto modules = laam::generateRapidPrintProgram(longPath(300));
  const Execution ex = execute(modules);
  ASSERT_TRUE(ex.errors.empty()) << join(ex.errors);
  expectFineRule(ex, "doLaserOn", "z1");
  std::size_t fines = 0;
  for (const auto& m : ex.moves) fines += m.zone == "fine";
  EXPECT_GT(fines, 3u);
  EXPECT_LT(fines, ex.moves.size() / 2);
}

TEST(RapidWriterRules, ZeroLengthTravelKeepsTracksSeparate) {
  ToolPath p;
  p.segments.push_back(seg({0, 0, 0.001}, {0.01, 0, 0.001}, true));
  p.segments.push_back(seg({0.01, 0, 0.001}, {0.01, 0, 0.001}, false));  // zero length
  p.segments.push_back(seg({0.01, 0, 0.001}, {0.02, 0, 0.001}, true));
  p.segments.push_back(seg({0.02, 0, 0.001}, {0.03, 0, 0.001}, true));  // continues the run
  const auto modules = laam::generateRapidPrintProgram(p);
  const Execution ex = execute(modules);
  ASSERT_TRUE(ex.errors.empty()) << join(ex.errors);
  const std::string& t = modules[0].text;
  // Track 1: on+off in one TriggL, ending fine; track 2: on at start, off at end of the run.
  EXPECT_NE(t.find("TriggL pT000002, vLaamPrint1, trLaserOn \\T2:=trLaserOff, fine,"), std::string::npos) << t;
  EXPECT_NE(t.find("TriggL pT000003, vLaamPrint1, trLaserOn, z1,"), std::string::npos) << t;
  EXPECT_NE(t.find("TriggL pT000004, vLaamPrint1, trLaserOff, fine,"), std::string::npos) << t;
  EXPECT_EQ(ex.moves.size(), 6u);
}

TEST(RapidWriterRules, SplittingBoundsRoutinesAndModulesAndKeepsOrder) {
  const ToolPath path = longPath(5000);
  laam::RapidPrintOptions o;
  o.max_targets_per_routine = 500;
  o.max_targets_per_module = 2000;
  const auto modules = laam::generateRapidPrintProgram(path, o);
  EXPECT_GE(modules.size(), 3u);
  const Execution ex = execute(modules);
  expectExecutesPath(ex, path, "doLaserOn");
  for (const auto& [routine, n] : ex.moves_per_routine) {
    EXPECT_LE(n, o.max_targets_per_routine) << routine;
  }
  for (const auto& [routine, n] : ex.calls_per_routine) EXPECT_LE(n, o.max_targets_per_routine) << routine;
  std::size_t declared = 0;
  for (const auto& m : modules) {
    const std::size_t targets = countOccurrences(m.text, "CONST robtarget ");
    EXPECT_LE(targets, o.max_targets_per_module) << m.name;
    EXPECT_GT(targets, 0u) << m.name;
    declared += targets;
  }
  EXPECT_EQ(declared, ex.moves.size());  // every declared target is used exactly once
  // Track routines are called in name order.
  std::vector<std::string> sorted = ex.routine_order;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, ex.routine_order);
  EXPECT_EQ(ex.routine_order.size(), (ex.moves.size() - 2 + 499) / 500);
  const auto violations = allStaticViolations(modules);
  EXPECT_TRUE(violations.empty()) << join(violations);
}

TEST(RapidWriterRules, GroupRoutinesWhenMainWouldCallTooMany) {
  const ToolPath path = longPath(40);
  laam::RapidPrintOptions o;
  o.max_targets_per_routine = 4;
  o.max_targets_per_module = 9;
  const auto modules = laam::generateRapidPrintProgram(path, o);
  const Execution ex = execute(modules);
  expectExecutesPath(ex, path, "doLaserOn");
  EXPECT_GT(ex.calls_per_routine.size(), 1u);  // main -> groups -> tracks
  for (const auto& [routine, n] : ex.calls_per_routine) EXPECT_LE(n, 4u) << routine;
  for (const auto& [routine, n] : ex.moves_per_routine) EXPECT_LE(n, 4u) << routine;
  for (const auto& m : modules) EXPECT_LE(countOccurrences(m.text, "CONST robtarget "), 9u) << m.name;
  o.max_targets_per_routine = 2;
  o.max_targets_per_module = 4;
  EXPECT_THROW(laam::generateRapidPrintProgram(path, o), std::invalid_argument);
}

TEST(RapidWriterRules, MillimetreConversionIsExact) {
  ToolPath p;
  p.segments.push_back(seg({0.0125, -0.0125, 0.0125}, {0.1, 0.2, 0.0125}, true));
  const auto modules = laam::generateRapidPrintProgram(p);
  EXPECT_NE(modules[0].text.find("robtarget pT000001:=[[12.500,-12.500,12.500],"), std::string::npos)
      << modules[0].text;
  EXPECT_NE(modules[0].text.find("robtarget pT000002:=[[100.000,200.000,12.500],"), std::string::npos);
  EXPECT_EQ(laam::formatRapidMillimetres(0.0125), "12.500");
  EXPECT_EQ(laam::formatRapidMillimetres(-0.0125), "-12.500");
  EXPECT_EQ(laam::formatRapidMillimetres(1e-6), "0.001");
  EXPECT_EQ(laam::formatRapidMillimetres(-4e-7), "0.000");  // never "-0.000"
  EXPECT_EQ(laam::formatRapidMillimetres(1.2345678), "1234.568");
  EXPECT_EQ(laam::formatRapidMillimetres(0.3), "300.000");
  EXPECT_EQ(laam::formatRapidFixed(2.5, 0), "3");
  EXPECT_EQ(laam::formatRapidFixed(-2.5, 0), "-3");
  EXPECT_EQ(laam::formatRapidFixed(0.70710678, 6), "0.707107");
  EXPECT_EQ(laam::formatRapidFixed(-0.0000001, 6), "0.000000");
  EXPECT_THROW(laam::formatRapidFixed(std::nan(""), 3), std::invalid_argument);
}

TEST(RapidWriterRules, NumbersIgnoreTheLocale) {
  const std::string before = laam::generateRapidPrintProgram(twoTrackPath())[0].text;
  const char* old = std::setlocale(LC_ALL, nullptr);
  const std::string saved = old ? old : "C";
  bool switched = false;
  for (const char* name : {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "C.UTF-8"}) {
    if (std::setlocale(LC_ALL, name)) {
      switched = true;
      break;
    }
  }
  std::locale::global(std::locale::classic());
  const std::string after = laam::generateRapidPrintProgram(twoTrackPath())[0].text;
  std::setlocale(LC_ALL, saved.c_str());
  EXPECT_EQ(before, after) << (switched ? "locale changed the output" : "");
}

TEST(RapidWriterRules, ScanProgram) {
  std::vector<laam::ScanPass> passes;
  for (int i = 0; i < 7; ++i) {
    const double y = 0.004 * i;
    passes.push_back({{i % 2 ? 0.05 : 0.0, y, 0.1}, {i % 2 ? 0.0 : 0.05, y, 0.1}});
  }
  passes.push_back({passes.back().end, passes.back().end + Point3(0.0, 0.02, 0.0)});  // contiguous
  laam::RapidScanOptions o;
  o.max_targets_per_routine = 5;
  o.max_targets_per_module = 12;
  const auto modules = laam::generateRapidScanProgram(passes, o);
  EXPECT_GT(modules.size(), 1u);
  const auto violations = allStaticViolations(modules);
  EXPECT_TRUE(violations.empty()) << join(violations);
  const Execution ex = execute(modules);
  ASSERT_TRUE(ex.errors.empty()) << join(ex.errors);
  std::string all;
  for (const auto& m : modules) all += m.text;
  EXPECT_EQ(countOccurrences(all, "doLaserOn, 1"), 0u);
  EXPECT_EQ(ex.outputs_at_first_move.at("doLaserOn"), 0);
  EXPECT_EQ(ex.outputs_at_first_move.at("doScanTrigger"), 0);
  std::size_t scanned = 0;
  for (const auto& m : ex.moves) {
    EXPECT_EQ(m.outputs.at("doLaserOn"), 0) << m.target;
    if (m.outputs.at("doScanTrigger") == 1) {
      ++scanned;
      EXPECT_EQ(m.instruction, "TriggL");
      EXPECT_EQ(m.speed_mm_s, 20.0);
    } else {
      EXPECT_EQ(m.speed_mm_s, 50.0);
    }
  }
  EXPECT_EQ(scanned, passes.size());
  // Each pass: on at its start, off at its end, in order.
  std::size_t k = 0;
  for (const auto& m : ex.moves) {
    if (m.outputs.at("doScanTrigger") == 1) {
      EXPECT_EQ(m.xyz, xyzText(passes[k].end)) << k;
      ++k;
    }
  }
  EXPECT_EQ(ex.outputs.at("doScanTrigger"), 0);
  EXPECT_EQ(ex.outputs.at("doLaserOn"), 0);
  expectFineRule(ex, "doScanTrigger", "z1");
  EXPECT_NE(all.find("TriggIO trScanOn, 0 \\Start \\DOp:=doScanTrigger, 1;"), std::string::npos);
  EXPECT_NE(all.find("TriggIO trScanOff, 0 \\DOp:=doScanTrigger, 0;"), std::string::npos);
}

// --- validation ---------------------------------------------------------------------------------

namespace {
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no std::invalid_argument>";
}
}  // namespace

TEST(RapidWriterValidation, RejectsBadInputWithOneLineMessages) {
  std::vector<std::pair<std::string, std::string>> cases;  // message, expected fragment
  auto print = [](ToolPath p, laam::RapidPrintOptions o = {}) {
    return errorOf([&] { laam::generateRapidPrintProgram(p, o); });
  };
  ToolPath nan_path = twoTrackPath();
  nan_path.segments[1].end.y() = std::nan("");
  cases.emplace_back(print(nan_path), "segment 1 end");
  cases.emplace_back(print(ToolPath{}), "empty");
  ToolPath zero_speed = twoTrackPath();
  zero_speed.segments[2].speed = 0.0;
  cases.emplace_back(print(zero_speed), "segment 2 speed");
  ToolPath neg_speed = twoTrackPath();
  neg_speed.segments[0].speed = -0.02;
  cases.emplace_back(print(neg_speed), "positive");
  ToolPath mm_speed = twoTrackPath();
  mm_speed.segments[0].speed = 20.0;  // mm/s passed as m/s
  cases.emplace_back(print(mm_speed), "m/s");
  ToolPath mm_coord = twoTrackPath();
  mm_coord.segments[0].end.x() = 30.0;  // mm passed as m
  cases.emplace_back(print(mm_coord), "metres");
  ToolPath degenerate;
  degenerate.segments.push_back(seg({0, 0, 0}, {0, 0, 0}, true));
  cases.emplace_back(print(degenerate), "1 um");
  laam::RapidPrintOptions o;
  o.module_name = "1abc";
  cases.emplace_back(print(twoTrackPath(), o), "module_name");
  o = {};
  o.module_name = std::string(33, 'A');
  cases.emplace_back(print(twoTrackPath(), o), "module_name");
  o = {};
  o.module_name = std::string(28, 'A');  // a valid identifier, but <name>_M002 would not be
  cases.emplace_back(print(twoTrackPath(), o), "longer than 27");
  o = {};
  o.routine_prefix = "Track-";
  cases.emplace_back(print(twoTrackPath(), o), "routine_prefix");
  o = {};
  o.tool.name = "PROC";
  cases.emplace_back(print(twoTrackPath(), o), "tool.name");
  o = {};
  o.laser_output = "doLaser\xC3\xA4";
  cases.emplace_back(print(twoTrackPath(), o), "laser_output '<non-ASCII text>'");
  o = {};
  o.comment = "Schwei\xC3\x9F";
  cases.emplace_back(print(twoTrackPath(), o), "ASCII");
  o = {};
  o.wobj.ufmec = std::string(81, 'S');
  cases.emplace_back(print(twoTrackPath(), o), "80");
  o = {};
  o.wobj.name = "TLAAMLASER";  // RAPID names are case-insensitive
  cases.emplace_back(print(twoTrackPath(), o), "clash");
  o = {};
  o.travel_speed = 0.0;
  cases.emplace_back(print(twoTrackPath(), o), "travel_speed");
  o = {};
  o.tool.mass = 0.0;
  cases.emplace_back(print(twoTrackPath(), o), "mass");
  o = {};
  o.target.orientation = Eigen::Quaterniond(0, 0, 0, 0);
  cases.emplace_back(print(twoTrackPath(), o), "quaternion");
  o = {};
  o.process_outputs = {"doLaserOn"};
  cases.emplace_back(print(twoTrackPath(), o), "twice");
  o = {};
  o.laser_on_lag = std::nan("");
  cases.emplace_back(print(twoTrackPath(), o), "laser_on_lag");
  o = {};
  o.max_targets_per_routine = 0;
  cases.emplace_back(print(twoTrackPath(), o), "max_targets_per_routine");
  cases.emplace_back(errorOf([] { laam::generateRapidScanProgram({}); }), "empty");
  cases.emplace_back(errorOf([] { laam::generateRapidScanProgram({{{0, 0, 0}, {0, 0, 0}}}); }), "scan pass 0");
  cases.emplace_back(errorOf([] {
                       laam::RapidScanOptions so;
                       so.scan_speed = -1.0;
                       laam::generateRapidScanProgram({{{0, 0, 0}, {0.1, 0, 0}}}, so);
                     }),
                     "scan_speed");
  for (const auto& [message, fragment] : cases) {
    EXPECT_NE(message.find(fragment), std::string::npos) << "message: " << message << "\nexpected: " << fragment;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.rfind("RAPID writer: ", 0), 0u) << message;
  }
}

TEST(RapidWriterValidation, Identifiers) {
  EXPECT_TRUE(laam::isValidRapidIdentifier("a"));
  EXPECT_TRUE(laam::isValidRapidIdentifier("doLaserOn"));
  EXPECT_TRUE(laam::isValidRapidIdentifier(std::string(32, 'x')));
  EXPECT_FALSE(laam::isValidRapidIdentifier(std::string(33, 'x')));
  EXPECT_FALSE(laam::isValidRapidIdentifier(""));
  EXPECT_FALSE(laam::isValidRapidIdentifier("_a"));
  EXPECT_FALSE(laam::isValidRapidIdentifier("9a"));
  EXPECT_FALSE(laam::isValidRapidIdentifier("a-b"));
  EXPECT_FALSE(laam::isValidRapidIdentifier("endmodule"));
  EXPECT_FALSE(laam::isValidRapidIdentifier("caf\xC3\xA9"));
}

TEST(RapidWriterFiles, WritesModulesAndProgramFile) {
  const auto modules = laam::generateRapidPrintProgram(optionsPath(), optionsVariant());
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("laam_rapid_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto written = laam::writeRapidProgram(modules, dir.string(), "LAAM_OPT");
  ASSERT_EQ(written.size(), modules.size() + 1);
  for (std::size_t i = 0; i < modules.size(); ++i) {
    EXPECT_EQ(readFile((dir / (modules[i].name + ".mod")).string()), modules[i].text);
  }
  const std::string pgf = readFile((dir / "LAAM_OPT.pgf").string());
  EXPECT_NE(pgf.find("<Module>LAAM_OPT.mod</Module>"), std::string::npos);
  EXPECT_LT(pgf.find("LAAM_OPT.mod"), pgf.find("LAAM_OPT_M002.mod"));
  EXPECT_THROW(laam::writeRapidProgram(modules, dir.string(), "bad/name"), std::invalid_argument);
  EXPECT_THROW(laam::writeRapidProgram(modules, (dir / "missing").string(), "P"), std::runtime_error);
  std::filesystem::remove_all(dir);
}
