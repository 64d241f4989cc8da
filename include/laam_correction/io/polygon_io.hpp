// Theoretical cross-sections as files: JSON
//   {"unit": "m" | "mm", "outer": [[x, y], ...], "holes": [[[x, y], ...], ...]}
// The unit field is required so a file never silently changes scale.
#pragma once

#include <string>

#include "laam_correction/geometry/geometry_types.hpp"

namespace laam {

/// Throws IoError (cloud_io.hpp) or InvalidPolygon (deposition_region.hpp) with a one-line reason.
PolygonWithHoles loadPolygonFile(const std::string& path);
/// Parses a cross-section from JSON text (the format above); throws like loadPolygonFile.
PolygonWithHoles parsePolygonJson(const std::string& text);

}  // namespace laam
