// The supervisor's progress accounting (BuildProgress): feedback per step and cycle, the nominal
// height at each scan, the outcome of the cycles done so far, and the result message.
#include <gtest/gtest.h>

#include "laam_correction/cad/stl_shapes.hpp"
#include "laam_correction/cell/build_progress.hpp"

using namespace laam;

namespace {

CycleRecord record(int cycle, int layers, double height_after, int correction_layers = 0, int next = 8) {
  CycleRecord r;
  r.cycle = cycle;
  r.nominal_layers = layers;
  r.height_after = height_after;
  r.delta_h = 0.001 * cycle;
  r.correction_layers = correction_layers;
  r.corrected = correction_layers > 0;
  r.next_layers = next;
  return r;
}

}  // namespace

TEST(BuildProgress, StartsWithTargetAndPlannedCycles) {
  BuildProgress p(0.0005, 0.004, 0.016, true);
  EXPECT_DOUBLE_EQ(p.feedback().target_height, 0.016);
  EXPECT_EQ(p.feedback().cycles, 4);
  BuildProgress q(0.0005, 0.004, 0.0145, true);  // 29 layers: 4 cycles of 8, the last short
  EXPECT_EQ(q.feedback().cycles, 4);
}

TEST(BuildProgress, ProgressCountsLayers) {
  BuildProgress p(0.0005, 0.004, 0.016, true);
  p.onStep(BuildStep::Deposit, 1, 1, 8, 0.0);
  EXPECT_EQ(p.feedback().step, "deposit");
  EXPECT_EQ(p.feedback().cycle, 1);
  EXPECT_EQ(p.feedback().layer, 1);
  EXPECT_EQ(p.feedback().layers, 8);
  EXPECT_DOUBLE_EQ(p.feedback().progress, 0.0);
  p.onStep(BuildStep::Deposit, 1, 5, 8, 0.0);
  EXPECT_DOUBLE_EQ(p.feedback().progress, 4.0 / 32);
  p.onStep(BuildStep::Scan, 1, 0, 8, 0.0);
  EXPECT_DOUBLE_EQ(p.feedback().progress, 8.0 / 32);
  EXPECT_DOUBLE_EQ(p.nominalTop(), 0.004);
  p.onCycle(record(1, 8, 0.0038), 1e-7);
  p.onStep(BuildStep::Deposit, 2, 3, 9, 0.0);
  EXPECT_DOUBLE_EQ(p.feedback().progress, 10.0 / 32);
  p.onStep(BuildStep::Done, 2, 0, 9, 0.0);
  EXPECT_DOUBLE_EQ(p.feedback().progress, 1.0);
}

TEST(BuildProgress, NominalTopFollowsTheMeasuredHeightWithCorrection) {
  BuildProgress p(0.0005, 0.004, 0.016, true);
  p.onStep(BuildStep::Deposit, 1, 1, 8, 0.0);
  p.onStep(BuildStep::Scan, 1, 0, 8, 0.0);
  p.onCycle(record(1, 8, 0.0037), std::nullopt);
  p.onStep(BuildStep::Deposit, 2, 1, 9, 0.0);
  EXPECT_DOUBLE_EQ(p.nominalTop(), 0.004);  // set at the scan only
  p.onStep(BuildStep::Scan, 2, 0, 9, 0.0);
  EXPECT_DOUBLE_EQ(p.nominalTop(), 0.0037 + 9 * 0.0005);
}

TEST(BuildProgress, NominalTopIsNominalInOpenLoop) {
  BuildProgress p(0.0005, 0.004, 0.016, false);
  p.onStep(BuildStep::Deposit, 1, 1, 8, 0.0);
  p.onStep(BuildStep::Scan, 1, 0, 8, 0.0);
  p.onCycle(record(1, 8, 0.0037), std::nullopt);
  p.onStep(BuildStep::Deposit, 2, 1, 8, 0.0);
  p.onStep(BuildStep::Scan, 2, 0, 8, 0.0);
  EXPECT_DOUBLE_EQ(p.nominalTop(), 0.008);
}

TEST(BuildProgress, CycleFeedbackAndPlannedCycles) {
  BuildProgress p(0.0005, 0.004, 0.008, true);
  EXPECT_EQ(p.feedback().cycles, 2);
  p.onStep(BuildStep::Deposit, 2, 1, 8, 0.0);
  p.onStep(BuildStep::Correct, 2, 0, 8, 0.0021);  // this cycle's plan, before its record
  EXPECT_DOUBLE_EQ(p.feedback().delta_h, 0.0021);
  p.onStep(BuildStep::Plan, 2, 0, 8, 0.0033);  // not shown before the correct / update steps
  EXPECT_DOUBLE_EQ(p.feedback().delta_h, 0.0021);
  p.onStep(BuildStep::Update, 2, 0, 8, 0.0);  // none known: kept
  EXPECT_DOUBLE_EQ(p.feedback().delta_h, 0.0021);
  p.onCycle(record(2, 8, 0.0079, 2, 1), 3e-7);
  EXPECT_DOUBLE_EQ(p.feedback().delta_h, 0.002);
  EXPECT_DOUBLE_EQ(p.feedback().height, 0.0079);
  EXPECT_DOUBLE_EQ(p.feedback().volume_error, 3e-7);
  EXPECT_EQ(p.feedback().cycles, 3);  // corrected or more layers to come: one more cycle
  p.onCycle(record(3, 1, 0.008, 0, 0), std::nullopt);
  EXPECT_DOUBLE_EQ(p.feedback().volume_error, 0.0);
  EXPECT_EQ(p.feedback().cycles, 3);
}

TEST(BuildProgress, CycleNominalHeightIsCapped) {
  BuildProgress p(0.0005, 0.004, 0.010, true);
  EXPECT_DOUBLE_EQ(p.cycleNominalHeight(1), 0.004);
  EXPECT_DOUBLE_EQ(p.cycleNominalHeight(3), 0.010);
}

TEST(BuildProgress, PartialOutcomeSumsTheCyclesDone) {
  BuildProgress p(0.0005, 0.004, 0.016, true);
  EXPECT_TRUE(p.partialOutcome({}, false).cycles.empty());
  p.onCycle(record(1, 8, 0.0038, 2), std::nullopt);
  p.onCycle(record(2, 9, 0.0079, 1), std::nullopt);
  const BuildOutcome o = p.partialOutcome({}, true);
  ASSERT_EQ(o.cycles.size(), 2u);
  EXPECT_EQ(o.nominal_layers, 17);
  EXPECT_EQ(o.correction_layers, 3);
  EXPECT_DOUBLE_EQ(o.final_height, 0.0079);
  EXPECT_TRUE(o.cancelled);
  // A runner's outcome (cancelled between steps) already counts every layer laid, including
  // the 3 of an unfinished third cycle: its totals stand, the finished cycles are not added again.
  BuildOutcome runner;
  runner.nominal_layers = 20;
  runner.correction_layers = 3;
  runner.final_height = 0.001;
  const BuildOutcome r = p.partialOutcome(runner, true);
  EXPECT_EQ(r.cycles.size(), 2u);
  EXPECT_EQ(r.nominal_layers, 20);
  EXPECT_EQ(r.correction_layers, 3);
  EXPECT_DOUBLE_EQ(r.final_height, 0.0079);
}

TEST(BuildProgress, ResultMessage) {
  EXPECT_EQ(buildResultMessage(true, "", 0.01), "cancelled");
  EXPECT_EQ(buildResultMessage(true, "cancelled during scan: stopped", 0.01), "cancelled during scan: stopped");
  EXPECT_EQ(buildResultMessage(false, "bridge down", 0.01), "build failed: bridge down");
  EXPECT_EQ(buildResultMessage(false, "", 0.016), "built to 16.000000 mm");
}

TEST(BuildProgress, VolumeErrorAgainstTheCappedNominalPart) {
  const PartMesh part(boxMesh(0.010, 0.010, 0.004));
  HeightGrid exact = makeHeightGrid(-0.01, 0.01, -0.01, 0.01, 2e-4, 0.0);
  for (int iy = 0; iy < exact.height; ++iy)
    for (int ix = 0; ix < exact.width; ++ix)
      if (std::abs(exact.cellX(ix)) < 0.005 && std::abs(exact.cellY(iy)) < 0.005) exact.at(ix, iy) = 0.002f;
  // Built to 2 mm and compared with the part up to 2 mm: only the outline's cells differ.
  const double at_2mm = nominalVolumeError(exact, part, 0.0005, 0.002);
  const double at_4mm = nominalVolumeError(exact, part, 0.0005, 0.004);
  EXPECT_LT(at_2mm, 0.1 * 0.010 * 0.010 * 0.002);
  EXPECT_NEAR(at_4mm - at_2mm, 0.010 * 0.010 * 0.002, 0.15 * 0.010 * 0.010 * 0.002);
}
