// Drawing a plan like the paper's Figs. 10, 13 and 14 (OpenCV): one panel per correction layer
// with the projected points, cluster hulls, the deposition region (blue), laser-on segments
// (red) and laser-off segments (green).
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "laam_correction/planner/correction_planner.hpp"

namespace laam {

/// Draws the plan, one panel_size_px panel per correction layer (a single panel when there is none).
cv::Mat drawPlan(const CorrectionPlan& plan, const PolygonWithHoles& cross_section, int panel_size_px = 600);

/// Encodes as PNG and writes atomically. Throws IoError.
void writePlanImage(const std::string& path, const CorrectionPlan& plan, const PolygonWithHoles& cross_section);

}  // namespace laam
