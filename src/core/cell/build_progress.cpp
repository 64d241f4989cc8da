#include "laam_correction/cell/build_progress.hpp"

#include <algorithm>
#include <cmath>

#include "laam_correction/cad/part_nominal.hpp"

namespace laam {

BuildProgress::BuildProgress(double layer_height, double cycle_height, double total_height, bool correction)
    : h_(layer_height), hn_(cycle_height), total_(total_height), correction_(correction) {
  const int per_cycle = static_cast<int>(std::lround(hn_ / h_));
  total_layers_ = static_cast<int>(std::lround(total_ / h_));
  fb_.target_height = total_;
  fb_.cycles = static_cast<int>(std::ceil(total_layers_ / double(per_cycle)));
}

void BuildProgress::onStep(BuildStep step, int cycle, int layer, int layers, double last_plan_delta_h) {
  fb_.step = buildStepName(step);
  fb_.cycle = cycle;
  fb_.layer = layer;
  fb_.layers = layers;
  if (step == BuildStep::Deposit) cycle_layers_ = layers;
  if (step == BuildStep::Scan) nominal_top_ = height_ + cycle_layers_ * h_;
  if ((step == BuildStep::Correct || step == BuildStep::Update) && last_plan_delta_h > 0)
    fb_.delta_h = last_plan_delta_h;  // this cycle's plan, before its record
  int done = layers_before_ + (step == BuildStep::Deposit ? layer - 1 : cycle_layers_);
  if (step == BuildStep::Done) done = total_layers_;
  fb_.progress = std::min(1.0, done / double(std::max(1, total_layers_)));
}

void BuildProgress::onCycle(const CycleRecord& rec, std::optional<double> volume_error) {
  height_ = correction_ ? rec.height_after : nominal_top_;
  layers_before_ += rec.nominal_layers;
  cycles_.push_back(rec);
  fb_.delta_h = rec.delta_h;
  fb_.height = rec.height_after;
  fb_.volume_error = volume_error.value_or(0.0);
  if (rec.corrected) fb_.cycles = std::max(fb_.cycles, rec.cycle + 1);
  if (rec.next_layers > 0) fb_.cycles = std::max(fb_.cycles, rec.cycle + 1);
}

double BuildProgress::cycleNominalHeight(int cycle) const { return std::min(cycle * hn_, total_); }

BuildOutcome BuildProgress::partialOutcome(BuildOutcome outcome, bool cancelled) const {
  outcome.cycles = cycles_;
  // A runner that returned (cancelled between steps) has counted every layer laid, including a
  // cycle it did not finish; one that threw left zeros: the finished cycles are the floor.
  int nominal = 0, correction = 0;
  for (const auto& c : cycles_) {
    nominal += c.nominal_layers;
    correction += c.correction_layers;
    outcome.final_height = c.height_after;
  }
  outcome.nominal_layers = std::max(outcome.nominal_layers, nominal);
  outcome.correction_layers = std::max(outcome.correction_layers, correction);
  outcome.cancelled = cancelled;
  return outcome;
}

std::string buildResultMessage(bool cancelled, const std::string& failure, double final_height) {
  if (!failure.empty()) return cancelled ? failure : "build failed: " + failure;
  return cancelled ? "cancelled" : "built to " + std::to_string(final_height * 1e3) + " mm";
}

double nominalVolumeError(const HeightGrid& map, const PartMesh& part, double layer_height, double height) {
  const NominalSurface full = nominalTopSurface(part, layer_height, 0.0);
  return absoluteVolumeError(map, [&](double x, double y) { return std::min(full(x, y), height); });
}

}  // namespace laam
