// The colours of every figure in one place: OpenCV's JET scale for values (heights) and
// matplotlib's "tab10" table for categories (clusters, cycles). BGR, as OpenCV draws.
#pragma once

#include <cstddef>
#include <opencv2/core.hpp>

namespace laam {

/// OpenCV's JET colour map at t in [0, 1] (clamped): blue (0) .. red (1), 256 steps.
cv::Vec3b jetColour(double t);

/// Entry i (0..9, wrapping) of matplotlib's tab10 categorical table, BGR.
cv::Scalar tab10Colour(std::size_t i);

}  // namespace laam
