// Tests of the RAPID writer: every documented rule (docs/rapid.md) checked on generated output
// -- static rules, laser switching, the fine rule, splitting, units, locale, the scan program.
#include <gtest/gtest.h>

#include <algorithm>
#include <clocale>
#include <locale>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "laam_correction/abb/rapid/rapid_writer.hpp"
#include "rapid_writer_checks.hpp"

using namespace rapid_writer_test;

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
