#include "laam_correction/cell/build_goal.hpp"

#include <cmath>

#include "laam_correction/cad/part_nominal.hpp"
#include "laam_correction/cad/stl_shapes.hpp"

namespace laam {

void validateCellBuildConfig(const CellBuildConfig& c) {
  const auto& s = c.default_part_size;
  if (s.size() != 3 || !(s[0] > 0 && s[1] > 0 && s[2] > 0))
    throw std::invalid_argument("CellSupervisor: ~default_part_size must be [sx, sy, sz] > 0 m");
}

PreparedBuild prepareBuild(const BuildGoal& goal, const CellBuildConfig& config, const BuildStrategy& strategy) {
  // Zeros take the cell's defaults (Table 1, the paper's block).
  const double h = goal.layer_height > 0 ? goal.layer_height : 0.0005;
  const double hn = goal.cycle_height > 0 ? goal.cycle_height : 8 * h;
  if (!(h <= 0.005) || hn < h - 1e-12)
    throw BuildGoalError("need 0 < layer_height <= 0.005 m and cycle_height >= layer_height");
  PreparedBuild b;
  try {
    const auto& size = config.default_part_size;
    b.soup = goal.part_file.empty() ? boxMesh(size.at(0), size.at(1), size.at(2))
                                    : readStl(goal.part_file, config.part_unit_scale);
    b.part = std::make_shared<PartMesh>(b.soup);
  } catch (const std::exception& e) {
    throw BuildGoalError(std::string("cannot use the part: ") + e.what());
  }
  const auto& part = b.part;
  const double part_height = part->max().z() - part->min().z();
  const double total = goal.total_height > 0 ? goal.total_height : part_height;
  if (std::abs(part->min().z()) > 1e-6)
    throw BuildGoalError("the part's bottom must be at z = 0 (the substrate top, workpiece frame); it is at " +
                         std::to_string(part->min().z()) + " m");
  if (total > part_height + 1e-9) throw BuildGoalError("total_height exceeds the part's height");

  BuildSpec& spec = b.spec;
  spec.nominal = config.nominal;
  spec.nominal.hatch_angles_rad = strategy.hatch_angles_rad;
  spec.nominal.edge_inset = strategy.nominal_edge_inset;
  spec.nominal.track_stride = strategy.nominal_track_stride;
  spec.correction_rounds = strategy.correction_rounds;
  spec.final_fill_to_top = strategy.final_fill_to_top;
  spec.final_peaks_below_top = strategy.final_peaks_below_top;
  if (spec.nominal.hatch_angles_rad.empty() || spec.nominal.track_stride < 1 || spec.correction_rounds < 1 ||
      !(spec.nominal.edge_inset >= 0.0 && spec.nominal.edge_inset < 0.005))
    throw BuildGoalError(
        "bad build strategy parameters: hatch_angles empty, nominal_track_stride or correction_rounds < 1, "
        "or nominal_edge_inset outside [0, 0.005) m");

  BuildInfo& info = b.info;
  info.label = std::string(goal.correction ? "corrected" : "open_loop");
  info.strategy = {
      {"hatch_angles_rad", spec.nominal.hatch_angles_rad}, {"nominal_edge_inset_m", spec.nominal.edge_inset},
      {"nominal_track_stride", spec.nominal.track_stride}, {"correction_rounds", spec.correction_rounds},
      {"final_fill_to_top", spec.final_fill_to_top},       {"final_peaks_below_top", spec.final_peaks_below_top}};
  info.strategy["planner"] = {{"region_inset_m", strategy.planner.region_inset},
                              {"end_trim_m", strategy.planner.end_trim},
                              {"track_stride", strategy.planner.track_stride},
                              {"alternate_hatch", strategy.planner.alternate_hatch}};
  info.part_file = goal.part_file;
  info.layer_height = h;
  info.cycle_height = hn;
  info.total_height = total;
  info.correction = goal.correction;
  info.seed = goal.seed;

  // The section just below z: at the part's top (the last scan) it is the top face's outline.
  spec.section_at = partSections(part);
  spec.layer_height = h;
  spec.cycle_height = hn;
  spec.total_height = total;
  spec.correction = goal.correction;
  spec.measure_after_correction = config.measure_after_correction;
  spec.planner = config.planner;
  spec.nominal.layer_height = h;
  spec.max_cycles = config.max_cycles;

  const Point3 lo = part->min(), hi = part->max();
  b.section = {{"centre_m", {0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y())}},
               {"size_m", {hi.x() - lo.x(), hi.y() - lo.y()}}};
  return b;
}

}  // namespace laam
