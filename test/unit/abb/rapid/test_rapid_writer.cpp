// Tests of the RAPID writer: golden files, the rule checkers themselves, input validation and
// file output. The rules on generated output are in test_rapid_writer_rules.cpp; the checkers
// and the small interpreter they use in rapid_writer_checks.hpp.
//
// Golden files: test/fixtures/rapid/. To regenerate after an intended change, run the test with
// LAAM_UPDATE_GOLDEN=1 and review the diff.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "laam_correction/abb/rapid/rapid_writer.hpp"
#include "rapid_writer_checks.hpp"

using namespace rapid_writer_test;

// --- golden files ---------------------------------------------------------------------------------

// The interlock (own golden file below) is left out of these, so that the emulator's and the
// interpreter's tests can run them without a PC heartbeat.
TEST(RapidWriterGolden, TwoTracksDefaultOptions) {
  laam::RapidPrintOptions o;
  o.interlock = false;
  const auto modules = laam::generateRapidPrintProgram(twoTrackPath(), o);
  ASSERT_EQ(modules.size(), 1u);
  EXPECT_EQ(modules[0].name, "LAAM_PRINT");
  expectGolden("print_two_tracks.mod", modules[0].text);
}

TEST(RapidWriterGolden, OptionsSplitOverModules) {
  laam::RapidPrintOptions o = optionsVariant();
  o.interlock = false;
  const auto modules = laam::generateRapidPrintProgram(optionsPath(), o);
  ASSERT_EQ(modules.size(), 2u);
  EXPECT_EQ(modules[0].name, "LAAM_OPT");
  EXPECT_EQ(modules[1].name, "LAAM_OPT_M002");
  for (const auto& m : modules) expectGolden("print_options_" + m.name + ".mod", m.text);
  expectGolden("print_options.pgf", laam::makeRapidProgramFile(modules));
}

TEST(RapidWriterGolden, ScanTwoPasses) {
  std::vector<laam::ScanPass> passes{{{0.0, -0.01, 0.1}, {0.03, -0.01, 0.1}}, {{0.03, 0.01, 0.1}, {0.0, 0.01, 0.1}}};
  laam::RapidScanOptions o;
  o.interlock = false;
  const auto modules = laam::generateRapidScanProgram(passes, o);
  ASSERT_EQ(modules.size(), 1u);
  EXPECT_EQ(modules[0].name, "LAAM_SCAN");
  expectGolden("scan_two_passes.mod", modules[0].text);
}

// The default: the event routine and the PC heartbeat watchdog (docs/controller_setup.md).
TEST(RapidWriterGolden, TwoTracksWithInterlock) {
  const auto modules = laam::generateRapidPrintProgram(twoTrackPath());
  ASSERT_EQ(modules.size(), 1u);
  expectGolden("print_interlock.mod", modules[0].text);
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
