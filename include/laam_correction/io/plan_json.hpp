// The plan as JSON (units stated inside the document: metres, m/s, seconds, m^2, m^3).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "laam_correction/io/atomic_write.hpp"  // writeFileAtomically, declared here before
#include "laam_correction/planner/correction_planner.hpp"

namespace laam {

/// The plan as JSON (metres, seconds; docs/file_formats.md), with the parameters and section it was made with.
nlohmann::json planToJson(const CorrectionPlan& plan, const PlannerParams& params,
                          const PolygonWithHoles& cross_section);

}  // namespace laam
