// The report of the experiment on the twin (cell/experiment.hpp), as laam_experiment prints and
// writes it: the table beside the paper's values, the per-cycle and error-breakdown tables,
// summary.json, and the figures (like Fig. 15 and Fig. 17). Metres inside; millimetres only in
// the printed tables and on the figures (their labels say so).
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "laam_correction/cell/experiment.hpp"

namespace laam {

/// The text laam_experiment prints after the builds: the comparison with the paper, then per
/// build its cycles, then where the final volume error lies.
std::string formatExperimentReport(const ExperimentConfig& config, const ExperimentResult& result);

/// summary.json (SI units): the paper's values and, per build shown, the volume error, final
/// height, correction layers and the cycle records.
nlohmann::json experimentSummary(const ExperimentConfig& config, const ExperimentResult& result);

/// The twin's map at every scan, coloured +-1.5 mm around the cycle's nominal top (JET): one row
/// per build shown, a column per scan; half (m) = the half side of the area drawn.
cv::Mat drawExperimentSurfaces(const ExperimentResult& result, double half);

/// XZ profiles at y = 0 after every scan, one plot per build shown; half (m) = half the x range.
cv::Mat drawExperimentProfiles(const ExperimentResult& result, double half);

}  // namespace laam
