// Program request checks (work envelope, speeds, laser only on deposition tracks).
#include <gtest/gtest.h>

#include "laam_correction/abb/rapid/program_validator.hpp"
#include "laam_correction/abb/rapid/rapid_writer.hpp"

using namespace laam;

namespace {

ToolSegment seg(double x0, double y0, double x1, double y1, bool on, double speed = 0.02) {
  ToolSegment s;
  s.start = Point3(x0, y0, 0.002);
  s.end = Point3(x1, y1, 0.002);
  s.laser_on = on;
  s.speed = speed;
  return s;
}

// A 40 mm square printed as two tracks (two sides each) joined by a travel move.
ToolPath square() {
  ToolPath p;
  p.segments = {seg(0, 0, 0.04, 0, true), seg(0.04, 0, 0.04, 0.04, true), seg(0.04, 0.04, 0.0, 0.04, false, 0.05),
                seg(0.0, 0.04, 0.0, 0.0, true)};
  return p;
}

}  // namespace

TEST(ProgramValidator, AcceptsSquareAndItsRapid) {
  ProgramLimits limits;
  const ToolPath path = square();
  EXPECT_TRUE(validatePrintPath(path, limits)) << validatePrintPath(path, limits).reason;
  EXPECT_TRUE(validateApproachRetract(path, 0.05, 0.05, limits));
  EXPECT_EQ(countDepositionTracks(path), 2u);
  const auto modules = generateRapidPrintProgram(path);
  const auto r = validateRapidLaserSwitching(modules, "doLaserOn", 2);
  EXPECT_TRUE(r) << r.reason;
}

TEST(ProgramValidator, EnvelopeViolationNamesSegmentAndAxis) {
  ProgramLimits limits;
  ToolPath path = square();
  path.segments[2].end.x() = -0.30;  // outside [-0.25, 0.25]
  path.segments[3].start.x() = -0.30;
  const auto r = validatePrintPath(path, limits);
  ASSERT_FALSE(r);
  EXPECT_NE(r.reason.find("segment 2 end"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("x must be in"), std::string::npos) << r.reason;

  path = square();
  path.segments[0].start.z() = std::nan("");
  EXPECT_FALSE(validatePrintPath(path, limits));

  // The generator's approach point (above the first target) must fit as well.
  limits.envelope_max.z() = 0.03;
  EXPECT_TRUE(validatePrintPath(square(), limits));
  const auto a = validateApproachRetract(square(), 0.05, 0.05, limits);
  ASSERT_FALSE(a);
  EXPECT_NE(a.reason.find("approach point"), std::string::npos);
}

TEST(ProgramValidator, SpeedLimits) {
  ProgramLimits limits;
  ToolPath path = square();
  path.segments[1].speed = 0.08;  // laser on, above 0.05
  auto r = validatePrintPath(path, limits);
  ASSERT_FALSE(r);
  EXPECT_NE(r.reason.find("segment 1 (laser on) speed 0.0800 m/s exceeds"), std::string::npos) << r.reason;
  path = square();
  path.segments[2].speed = 0.08;  // travel: allowed up to 0.25
  EXPECT_TRUE(validatePrintPath(path, limits));
  path.segments[2].speed = 0.0;
  EXPECT_FALSE(validatePrintPath(path, limits));
  path.segments[2].speed = INFINITY;
  EXPECT_FALSE(validatePrintPath(path, limits));
}

TEST(ProgramValidator, PrintNeedsDepositionAndScanNeverDeposits) {
  ProgramLimits limits;
  ToolPath travel_only;
  travel_only.segments = {seg(0, 0, 0.01, 0, false)};
  EXPECT_FALSE(validatePrintPath(travel_only, limits));
  EXPECT_FALSE(validatePrintPath(ToolPath{}, limits));

  EXPECT_TRUE(validateScanPath(travel_only, 0.02, limits));
  const auto r = validateScanPath(square(), 0.02, limits);
  ASSERT_FALSE(r);
  EXPECT_NE(r.reason.find("segment 0 of a scan program has the laser on"), std::string::npos);
  EXPECT_FALSE(validateScanPath(travel_only, 0.5, limits));  // scan speed above travel limit
}

TEST(ProgramValidator, TrackCountFollowsWriterRules) {
  ToolPath p;
  p.segments = {seg(0, 0, 0.01, 0, true), seg(0.01, 0, 0.01, 0, false),    // dropped travel splits
                seg(0.01, 0, 0.02, 0, true), seg(0.03, 0, 0.04, 0, true),  // gap splits
                seg(0.04, 0, 0.05, 0, true)};                              // continues
  EXPECT_EQ(countDepositionTracks(p), 3u);
  const auto modules = generateRapidPrintProgram(p);
  EXPECT_TRUE(validateRapidLaserSwitching(modules, "doLaserOn", 3));
  EXPECT_FALSE(validateRapidLaserSwitching(modules, "doLaserOn", 2));
}

TEST(ProgramValidator, TamperedRapidIsRejected) {
  const ToolPath path = square();
  auto modules = generateRapidPrintProgram(path);
  ASSERT_FALSE(modules.empty());
  auto with_setdo = modules;
  const auto pos = with_setdo[0].text.find("ENDPROC");
  ASSERT_NE(pos, std::string::npos);
  with_setdo[0].text.insert(pos, "    setdo doLaserOn,1;\n");
  const auto r = validateRapidLaserSwitching(with_setdo, "doLaserOn", 2);
  ASSERT_FALSE(r);
  EXPECT_NE(r.reason.find("outside a path trigger"), std::string::npos);

  // A commented-out SetDO is harmless.
  auto commented = modules;
  commented[0].text.insert(commented[0].text.find("ENDPROC"), "    ! SetDO doLaserOn, 1;\n");
  EXPECT_TRUE(validateRapidLaserSwitching(commented, "doLaserOn", 2));

  // Laser switched on a different output by the on-trigger.
  auto other = modules;
  for (auto& m : other) {
    const auto p = m.text.find("\\DOp:=doLaserOn, 1");
    if (p != std::string::npos) m.text.replace(p, 18, "\\DOp:=doPowder, 1");
  }
  EXPECT_FALSE(validateRapidLaserSwitching(other, "doLaserOn", 2));
  // Wrong output name asked for.
  EXPECT_FALSE(validateRapidLaserSwitching(modules, "doOther", 2));
}

TEST(ProgramValidator, BadLimitsThrow) {
  ProgramLimits l;
  EXPECT_NO_THROW(checkProgramLimits(l));
  l.envelope_min.x() = 1.0;
  EXPECT_THROW(checkProgramLimits(l), std::invalid_argument);
  l = ProgramLimits{};
  l.min_speed = 0.0;
  EXPECT_THROW(checkProgramLimits(l), std::invalid_argument);
}

TEST(ProgramValidator, ScanProgramNeverSwitchesTheLaserOn) {
  std::vector<ScanPass> passes = {{Point3(0, 0, 0.05), Point3(0.04, 0, 0.05)},
                                  {Point3(0, 0.01, 0.05), Point3(0.04, 0.01, 0.05)}};
  const auto modules = generateRapidScanProgram(passes);
  const auto r = validateRapidLaserSwitching(modules, "doLaserOn", 0);
  EXPECT_TRUE(r) << r.reason;
  EXPECT_FALSE(validateRapidLaserSwitching(modules, "doLaserOn", 1));
}

TEST(ProgramValidator, FinePointSwitching) {
  using LS = RapidPrintOptions::LaserSwitching;
  RapidPrintOptions o;
  o.laser_switching = LS::FinePoints;
  const auto modules = generateRapidPrintProgram(square(), o);
  auto r = validateRapidLaserSwitching(modules, "doLaserOn", 2, LS::FinePoints);
  EXPECT_TRUE(r) << r.reason;
  EXPECT_FALSE(validateRapidLaserSwitching(modules, "doLaserOn", 3, LS::FinePoints));
  // The trigger rules refuse it (SetDO on), the fine-point rules refuse a trigger program.
  EXPECT_FALSE(validateRapidLaserSwitching(modules, "doLaserOn", 2, LS::Trigger));
  EXPECT_FALSE(validateRapidLaserSwitching(generateRapidPrintProgram(square()), "doLaserOn", 2, LS::FinePoints));

  // Switched on while the robot is still moving (the move before is not a fine point).
  const std::string& t = modules[0].text;
  const auto on = t.find("    SetDO doLaserOn, 1;");
  ASSERT_NE(on, std::string::npos);
  const auto prev = t.rfind("fine,", on);
  ASSERT_NE(prev, std::string::npos);
  auto moving = modules;
  moving[0].text.replace(prev, 5, "z1,");
  r = validateRapidLaserSwitching(moving, "doLaserOn", 2, LS::FinePoints);
  ASSERT_FALSE(r);
  EXPECT_NE(r.reason.find("not standing at a fine point"), std::string::npos) << r.reason;
  // The switch-off removed: the laser would stay on through the travel move.
  const auto off = t.find("    SetDO doLaserOn, 0;", on);
  ASSERT_NE(off, std::string::npos);
  auto stays_on = modules;
  stays_on[0].text.erase(off, std::string("    SetDO doLaserOn, 0;\n").size());
  r = validateRapidLaserSwitching(stays_on, "doLaserOn", 2, LS::FinePoints);
  ASSERT_FALSE(r);
  EXPECT_NE(r.reason.find("on while it is on"), std::string::npos) << r.reason;
  // A dwell in the middle of a track.
  auto dwell = modules;
  const auto mid = dwell[0].text.find("    MoveL", dwell[0].text.find("WaitTime", on));
  ASSERT_NE(mid, std::string::npos);
  dwell[0].text.insert(dwell[0].text.find('\n', mid) + 1, "    WaitTime 1.000;\n");
  r = validateRapidLaserSwitching(dwell, "doLaserOn", 2, LS::FinePoints);
  ASSERT_FALSE(r);
  EXPECT_NE(r.reason.find("middle of a track"), std::string::npos) << r.reason;
}

TEST(ProgramValidator, FinePointSwitchingAcrossRoutinesAndTracksWithoutTravel) {
  // Tracks meeting end to start (no travel between them) and routines split every 5 moves: a
  // track may start a routine, right after the previous routine's fine point, or follow a
  // switch-off at the same standstill.
  using LS = RapidPrintOptions::LaserSwitching;
  ToolPath p;
  for (int k = 0; k < 12; ++k) {
    const double y = 0.002 * k;
    p.segments.push_back(seg(0.0, y, 0.02, y, true));
    p.segments.push_back(seg(0.02, y, 0.02, y, false));  // zero length: ends the track in place
    p.segments.push_back(seg(0.02, y, 0.0, y + 0.002, false, 0.05));
  }
  RapidPrintOptions o;
  o.laser_switching = LS::FinePoints;
  o.max_targets_per_routine = 5;
  const auto modules = generateRapidPrintProgram(p, o);
  auto r = validateRapidLaserSwitching(modules, "doLaserOn", countDepositionTracks(p), LS::FinePoints);
  EXPECT_TRUE(r) << r.reason << "\n" << modules[0].text;
  ToolPath q;  // two tracks, end to start, split by a zero-length laser-off segment
  q.segments = {seg(0.0, 0.0, 0.01, 0.0, true), seg(0.01, 0.0, 0.01, 0.0, false), seg(0.01, 0.0, 0.02, 0.0, true)};
  const auto qm = generateRapidPrintProgram(q, o);
  ASSERT_NE(qm[0].text.find("SetDO doLaserOn, 0;\n    ! Track 2, layer 0.\n    SetDO doLaserOn, 1;"), std::string::npos)
      << qm[0].text;
  r = validateRapidLaserSwitching(qm, "doLaserOn", 2, LS::FinePoints);
  EXPECT_TRUE(r) << r.reason;
}
