// A correction plan in a few lines of text, as plan_correction prints it: the points through
// the filter, delta h against h, each correction layer, the planning time and the warnings.
// Millimetres and milliseconds in the text (it says so); the plan itself is in metres.
#pragma once

#include <string>

#include "laam_correction/planner/correction_planner.hpp"

namespace laam {

/// The plan's summary, one '\n'-terminated line each (points, delta h, layers, time, warnings).
std::string formatPlanSummary(const CorrectionPlan& plan);

}  // namespace laam
