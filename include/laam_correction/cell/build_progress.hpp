// The CellSupervisor's accounting over one build: the BuildPart feedback (step, cycle i/N,
// layer j/n_i, delta h, height, volume error, progress), the nominal height the part should have
// at each scan, and the cycles finished so far (for the result of a build that fails midway).
// Units: metres, m^3.
#pragma once

#include <optional>
#include <string>

#include "laam_correction/cad/stl_slicer.hpp"
#include "laam_correction/cell/build_runner.hpp"
#include "laam_correction/twin/deposition_twin.hpp"

namespace laam {

/// What the BuildPart action's feedback carries.
struct BuildFeedback {
  std::string step;            ///< buildStepName of the running step
  int cycle = 0;               ///< i, 1-based
  int cycles = 0;              ///< N planned so far
  int layer = 0;               ///< j within the cycle, 1-based (0 when not depositing)
  int layers = 0;              ///< n_i
  double delta_h = 0.0;        ///< m, last measured peak-to-valley
  double height = 0.0;         ///< m, measured part height
  double target_height = 0.0;  ///< m
  double volume_error = 0.0;   ///< m^3, so far (0 when unknown)
  double progress = 0.0;       ///< 0..1 of the whole build
};

/// Progress of one build, fed from runBuild's observer.
class BuildProgress {
 public:
  /// h, H_n, H_total (m); correction false: the height after a cycle is the nominal one.
  BuildProgress(double layer_height, double cycle_height, double total_height, bool correction);

  /// A step began (BuildObserver::on_step). last_plan_delta_h > 0: this cycle's plan's delta h,
  /// shown from the correct and update steps on (before the cycle's record has it).
  void onStep(BuildStep step, int cycle, int layer, int layers, double last_plan_delta_h);
  /// A cycle ended (BuildObserver::on_cycle); volume_error: the error so far, when known.
  void onCycle(const CycleRecord& rec, std::optional<double> volume_error);

  /// The feedback as of the last call.
  const BuildFeedback& feedback() const { return fb_; }
  /// m, what the part should measure now: the height before the cycle plus its n_i layers (set at each scan).
  double nominalTop() const { return nominal_top_; }
  /// m, the nominal part's height at the end of a cycle, min(i H_n, H_total): the volume error's cap.
  double cycleNominalHeight(int cycle) const;
  /// For a build that threw or was cancelled: `outcome` (the runner's, default-constructed when
  /// it threw) with the cycles finished so far, layer totals at least those cycles' sums (a
  /// runner's own totals already count them) and the last one's height as the final height.
  BuildOutcome partialOutcome(BuildOutcome outcome, bool cancelled) const;

 private:
  double h_, hn_, total_;
  bool correction_;
  int total_layers_;
  int layers_before_ = 0;  // nominal layers of the finished cycles
  int cycle_layers_ = 0;   // n_i of the running cycle
  double height_ = 0.0;    // m, the runner's height: measured (closed loop) or nominal (open loop)
  double nominal_top_ = 0.0;
  BuildFeedback fb_;
  std::vector<CycleRecord> cycles_;
};

/// The build result's message: "cancelled" (or why), "build failed: <failure>", or "built to <mm> mm"
/// (a goal refused before it began is "goal rejected: ...", said by the supervisor).
std::string buildResultMessage(bool cancelled, const std::string& failure, double final_height);

/// Integrated |z - z_nom| (m^3) of a height map against the part's nominal top surface
/// (layers of layer_height), capped at height: the nominal part built up to that height.
double nominalVolumeError(const HeightGrid& map, const PartMesh& part, double layer_height, double height);

}  // namespace laam
