// Shared helpers of the RAPID writer tests (see rapid_writer_checks.hpp).
#include "rapid_writer_checks.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "laam_correction/abb/rapid/rapid_lexicon.hpp"

#ifndef LAAM_TEST_FIXTURES_DIR
#error "LAAM_TEST_FIXTURES_DIR must be defined (path of test/fixtures)"
#endif

namespace rapid_writer_test {

using laam::rapid::kPi;

namespace {
const std::string kGoldenDir = std::string(LAAM_TEST_FIXTURES_DIR) + "/rapid";
}  // namespace

ToolSegment seg(const Point3& a, const Point3& b, bool on, int layer, double speed) {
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
  ASSERT_TRUE(probe.good()) << "missing golden file " << path << " (run with LAAM_UPDATE_GOLDEN=1 to create it)";
  const std::string golden = readFile(path);
  EXPECT_EQ(golden, text) << "generated text differs from " << path;
}

std::vector<std::string> asciiViolations(const std::string& text) {
  std::vector<std::string> v;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (!(c == '\n' || (c >= 0x20 && c <= 0x7E))) v.push_back("byte " + std::to_string(c) + " at " + std::to_string(i));
  }
  return v;
}

namespace {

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

}  // namespace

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
    if (m.text.rfind("MODULE " + m.name + "\n", 0) != 0)
      all.push_back(m.name + ": MODULE line does not match the name");
  }
  return all;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& e : v) s += e + "\n";
  return s;
}

namespace {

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
    // The interlock's set-up in main (interrupts only; its TRAPs are checked by the interpreter).
    static const std::regex interlock(
        R"(^IDelete \w+;$|^CONNECT \w+ WITH \w+;$|^ISignalDO \w+, 2, \w+;$|^ITimer [0-9]+\.[0-9]{3}, \w+;$)");
    for (const auto& line : it->second.body) {
      std::smatch m;
      if (std::regex_match(line, m, setdo)) {
        setOutput(m[1], std::stoi(m[2]));
      } else if (std::regex_match(line, m, trio) || std::regex_match(line, m, treq)) {
        if (!triggdecl.count({mod, m[1]}))
          ex.errors.push_back("triggdata not declared in module: " + std::string(m[1]));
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
      } else if (std::regex_match(line, m, other) || std::regex_match(line, m, interlock)) {
        // no effect on the checked state
      } else {
        ex.errors.push_back("unknown instruction in " + name + ": " + line);
      }
    }
  }

  void record(const std::string& instr, const std::string& mod, const std::string& target, const std::string& speed,
              const std::string& zone, const std::string& tool, const std::string& wobj, const std::string& routine) {
    if (!moved) {
      ex.outputs_at_first_move = ex.outputs;
      moved = true;
    }
    ExecMove e;
    e.instruction = instr;
    e.target = target;
    auto t = targets.find({mod, target});
    if (t == targets.end())
      ex.errors.push_back("robtarget not declared in module " + mod + ": " + target);
    else
      e.xyz = t->second;
    auto s = speeds.find({mod, speed});
    if (s == speeds.end())
      ex.errors.push_back("speeddata not declared in module " + mod + ": " + speed);
    else
      e.speed_mm_s = s->second;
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

}  // namespace

Execution execute(const std::vector<RapidModule>& modules) {
  Interp in(modules);
  in.run("main", 0);
  return in.ex;
}

std::string xyzText(const Point3& p) {
  return laam::formatRapidMillimetres(p.x()) + "," + laam::formatRapidMillimetres(p.y()) + "," +
         laam::formatRapidMillimetres(p.z());
}

namespace {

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

}  // namespace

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
    EXPECT_EQ(ex.moves[i].zone, expect_fine ? std::string("fine") : zone) << "move " << i << " " << ex.moves[i].target;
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
  o.comment =
      "Golden test: TriggEquip lags, powder and gas outputs, positioner at 30/-90 deg, "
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

}  // namespace rapid_writer_test
