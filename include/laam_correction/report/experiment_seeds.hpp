// The experiment over seeds (laam_experiment --seeds N): per build, the paper's measure, the
// twin's ground truth inside the footprint and over the whole map, the final height error and the
// correction layers as mean ± sd (min–max) over the seeds; and the same as JSON (SI units).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "laam_correction/cell/experiment.hpp"

namespace laam {

/// The table printed for the seeds (one ExperimentResult per seed, the same builds shown in each).
/// Throws std::invalid_argument for no results.
std::string formatExperimentSeeds(const ExperimentConfig& cfg, const std::vector<ExperimentResult>& per_seed);
/// seeds.json: the seeds, per build the per-seed values and their statistics (m^3, m).
nlohmann::json experimentSeedsJson(const ExperimentConfig& cfg, const std::vector<ExperimentResult>& per_seed);

}  // namespace laam
