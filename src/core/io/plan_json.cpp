#include "laam_correction/io/plan_json.hpp"

namespace laam {
namespace {

using nlohmann::json;

json ringJson(const Ring& r) {
  json a = json::array();
  for (const auto& v : r.vertices) a.push_back({v.x(), v.y()});
  return a;
}

json polygonJson(const PolygonWithHoles& p) {
  json holes = json::array();
  for (const auto& h : p.holes) holes.push_back(ringJson(h));
  return {{"outer", ringJson(p.outer)}, {"holes", holes}};
}

json segmentsJson(const ToolPath& path) {
  json a = json::array();
  for (const auto& s : path.segments)
    a.push_back({{"start", {s.start.x(), s.start.y(), s.start.z()}},
                 {"end", {s.end.x(), s.end.y(), s.end.z()}},
                 {"laser_on", s.laser_on},
                 {"layer", s.layer},
                 {"speed", s.speed}});
  return a;
}

const char* statusName(HullStatus s) {
  switch (s) {
    case HullStatus::Ok:
      return "ok";
    case HullStatus::TooFewPoints:
      return "too_few_points";
    case HullStatus::Collinear:
      return "collinear";
  }
  return "unknown";
}

}  // namespace

json planToJson(const CorrectionPlan& plan, const PlannerParams& params, const PolygonWithHoles& cross_section) {
  json layers = json::array();
  for (const auto& l : plan.layers) {
    json clusters = json::array();
    for (const auto& c : l.clusters)
      clusters.push_back({{"id", c.id},
                          {"points", c.size},
                          {"core_points", c.core},
                          {"hull_status", statusName(c.hull.status)},
                          {"hull", ringJson(c.hull.ring)}});
    json region = json::array();
    for (const auto& p : l.region) region.push_back(polygonJson(p));
    layers.push_back({{"index", l.index},
                      {"z_ref", l.z_ref},
                      {"z_tool", l.z_tool},
                      {"points_above", l.above.size()},
                      {"noise_points", std::count(l.labels.begin(), l.labels.end(), DbscanResult::kNoise)},
                      {"clusters", clusters},
                      {"deposition_region", region},
                      {"region_area", l.region_area},
                      {"laser_on_length", l.toolpath.laserOnLength()},
                      {"laser_off_length", l.toolpath.laserOffLength()},
                      {"segments", segmentsJson(l.toolpath)}});
  }
  json unmeasured = json::array();
  for (const auto& p : plan.unmeasured) unmeasured.push_back(polygonJson(p));
  const auto& t = plan.times;
  return {
      {"format", "laam_correction/plan"},
      {"version", 1},
      {"units", {{"length", "m"}, {"speed", "m/s"}, {"time", "s"}, {"area", "m^2"}, {"volume", "m^3"}}},
      {"frame", "workpiece"},
      {"parameters",
       {{"voxel_size", params.filter.voxel_size},
        {"outlier_mean_k", params.filter.outlier_mean_k},
        {"outlier_stddev", params.filter.outlier_stddev},
        {"dbscan_eps", params.dbscan.eps},
        {"dbscan_min_pts", params.dbscan.min_pts},
        {"hull_delta", params.hull_delta},
        {"hull_core_only", params.hull_core_only},
        {"zigzag_dx", params.zigzag.dx},
        {"zigzag_dy", params.zigzag.dy},
        {"zigzag_nl", params.zigzag.nl},
        {"layer_height", params.layer_height},
        {"print_speed", params.print_speed},
        {"travel_speed", params.travel_speed},
        {"min_on_length", params.min_on_length},
        {"boundary_snap", params.boundary_snap},
        {"edge_margin", params.edge_margin},
        {"top_fraction", params.top_fraction},
        {"unmeasured_distance", params.unmeasured_distance},
        {"allow_unmeasured", params.allow_unmeasured},
        {"max_layers", params.max_layers}}},
      {"cross_section", polygonJson(cross_section)},
      {"filter",
       {{"input_points", plan.filter_stats.input},
        {"non_finite_dropped", plan.filter_stats.non_finite},
        {"after_voxel", plan.filter_stats.after_voxel},
        {"outliers_removed", plan.filter_stats.outliers},
        {"output_points", plan.filter_stats.output},
        {"points_inside_cross_section", plan.points_inside}}},
      {"z_min", plan.z_min},
      {"z_max", plan.z_max},
      {"z_mean", plan.z_mean},
      {"z_top", plan.z_top},
      {"delta_h", plan.delta_h},
      {"layer_height", plan.layer_height},
      {"decision", plan.correct ? "correct" : "no_correction"},
      {"decision_reason", plan.decision},
      {"above_top", plan.above_top},
      {"rim",
       {{"band", plan.rim_band},
        {"points", plan.rim_points},
        {"z_min", plan.rim_z_min},
        {"z_max", plan.rim_z_max},
        {"deviation", plan.rim_deviation}}},
      {"unmeasured",
       {{"distance", plan.unmeasured_distance},
        {"allowed", plan.unmeasured_allowed},
        {"area", plan.unmeasured_area},
        {"polygons", unmeasured}}},
      {"correction_layers", plan.layers.size()},
      {"volume_to_fill_to_top", plan.volume_below_top},
      {"volume_above_mean", plan.volume_above_mean},
      {"timings",
       {{"filter", t.filter},
        {"slice", t.slice},
        {"dbscan", t.dbscan},
        {"hull", t.hull},
        {"region", t.region},
        {"toolpath", t.toolpath},
        {"total", t.total}}},
      {"warnings", plan.warnings},
      {"layers", layers},
  };
}

}  // namespace laam
