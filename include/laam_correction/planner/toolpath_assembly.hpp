// Step 8: tool-path assembly. Consecutive grid lines that deposit alternate direction
// (zigzag); each line contributes its pieces from its first to its last laser-on piece, and
// laser-off travel joins one line to the next.
#pragma once

#include <vector>

#include "laam_correction/planner/line_segmentation.hpp"
#include "laam_correction/planner/toolpath.hpp"
#include "laam_correction/planner/zigzag.hpp"

namespace laam {

/// Height, layer index and speeds of the segments a layer's pieces become.
struct AssemblyParams {
  double z = 0.0;              // m, height of the nozzle focus for this layer
  int layer = 0;               // layer index stored in every segment
  double print_speed = 0.02;   // m/s on laser-on segments (Table 1)
  double travel_speed = 0.05;  // m/s on laser-off segments
  bool first_forward = true;   // first depositing line runs along +(dx, dy)
  double min_on_length = 0.0;  // m: laser-on pieces shorter than this become travel (a dot of
                               // deposit smaller than the melt pool only adds a bump)
};

/// Segments every line against the region and joins them into one path.
ToolPath assembleToolPath(const ZigzagGrid& grid, const std::vector<PolygonWithHoles>& region,
                          const AssemblyParams& params);

}  // namespace laam
