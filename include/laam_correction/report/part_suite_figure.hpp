// The figure of one part of the part suite (cell/part_suite.hpp): the first seed's final twin
// map open loop and corrected, coloured by the deviation from the part's nominal top surface,
// and their XZ profiles at y = 0 beside the nominal. Millimetres only on the labels.
#pragma once

#include <opencv2/core.hpp>

#include "laam_correction/cell/part_suite.hpp"

namespace laam {

/// Two maps (open loop, corrected: z - z_nom, -1.5 mm blue .. +1.5 mm red) and one XZ plot;
/// half (m) is the half side of the area drawn. Throws std::invalid_argument for empty maps.
cv::Mat drawSuitePart(const SuitePartResult& result, const NominalSurface& nominal, double half = 0.018);

}  // namespace laam
