#include "laam_correction/report/plan_summary.hpp"

#include "laam_correction/report/text_format.hpp"

namespace laam {

std::string formatPlanSummary(const CorrectionPlan& plan) {
  std::string s = formatText(
      "points: %zu read, %zu non-finite dropped, %zu after voxel grid, %zu outliers removed, %zu inside the "
      "cross-section\n",
      plan.filter_stats.input, plan.filter_stats.non_finite, plan.filter_stats.after_voxel, plan.filter_stats.outliers,
      plan.points_inside);
  s += formatText("delta h = %.3f mm (z %.3f .. %.3f mm), h = %.3f mm -> %s\n", plan.delta_h * 1e3, plan.z_min * 1e3,
                  plan.z_max * 1e3, plan.layer_height * 1e3,
                  plan.correct ? "correction required" : "no correction required");
  if (!plan.decision.empty()) s += formatText("decision: %s\n", plan.decision.c_str());
  if (plan.rim_band > 0.0)
    s += formatText("rim band %.3f mm: %zu points, z %.3f .. %.3f mm, rim deviation %.3f mm (not in delta h)\n",
                    plan.rim_band * 1e3, plan.rim_points, plan.rim_z_min * 1e3, plan.rim_z_max * 1e3,
                    plan.rim_deviation * 1e3);
  if (plan.unmeasured_area > 0.0)
    s += formatText("unmeasured (no scan point within %.3f mm): %.1f mm^2, %zu polygon(s), laser %s there\n",
                    plan.unmeasured_distance * 1e3, plan.unmeasured_area * 1e6, plan.unmeasured.size(),
                    plan.unmeasured_allowed ? "allowed" : "off");
  for (const auto& l : plan.layers)
    s += formatText(
        "  layer %d: z_ref %.3f mm, %zu points above, %zu clusters, region %.1f mm^2, laser-on %.1f mm, laser-off %.1f "
        "mm, %zu segments\n",
        l.index + 1, l.z_ref * 1e3, l.above.size(), l.clusters.size(), l.region_area * 1e6,
        l.toolpath.laserOnLength() * 1e3, l.toolpath.laserOffLength() * 1e3, l.toolpath.segments.size());
  const double per_layer = plan.layers.empty() ? 0.0 : (plan.times.total - plan.times.filter) / plan.layers.size();
  s += formatText("planning time: %.1f ms total (filter %.1f ms, %.1f ms per correction layer; paper: 3060 ms)\n",
                  plan.times.total * 1e3, plan.times.filter * 1e3, per_layer * 1e3);
  for (const auto& w : plan.warnings) s += formatText("warning: %s\n", w.c_str());
  return s;
}

}  // namespace laam
