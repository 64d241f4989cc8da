#include "laam_correction/report/experiment_seeds.hpp"

#include <stdexcept>

#include "laam_correction/report/seed_stats.hpp"
#include "laam_correction/report/text_format.hpp"

namespace laam {
namespace {

struct Quantity {
  const char* key;    // seeds.json
  const char* label;  // the printed table
  double scale;       // SI -> printed unit
  int decimals;
  double (*value)(const ExperimentRun&, double top);
};

const Quantity kQuantities[] = {
    {"paper_measure_volume_error", "paper's measure: final scan (mm^3)", 1e9, 1,
     [](const ExperimentRun& r, double) { return r.paper_measure.volume; }},
    {"volume_error_inside_footprint", "twin truth, inside the footprint (mm^3)", 1e9, 1,
     [](const ExperimentRun& r, double) { return r.footprint_error; }},
    {"volume_error", "twin truth, whole map (mm^3)", 1e9, 1,
     [](const ExperimentRun& r, double) { return r.volume_error; }},
    {"final_height_error", "final mean height - H (mm)", 1e3, 2,
     [](const ExperimentRun& r, double top) { return r.outcome.final_height - top; }},
    {"correction_layers", "correction layers", 1.0, 1,
     [](const ExperimentRun& r, double) { return double(r.outcome.correction_layers); }},
};

std::vector<double> values(const std::vector<ExperimentResult>& res, ExperimentBuild b, const Quantity& q, double top) {
  std::vector<double> v;
  for (const ExperimentResult& r : res) v.push_back(q.value(r.run(b), top));
  return v;
}

void requireResults(const std::vector<ExperimentResult>& res) {
  if (res.empty()) throw std::invalid_argument("experiment seeds: no results");
}

}  // namespace

std::string formatExperimentSeeds(const ExperimentConfig& cfg, const std::vector<ExperimentResult>& res) {
  requireResults(res);
  const double top = cfg.layers * ExperimentConfig::kLayerHeight;
  std::string s =
      formatText("\n%zu seeds, mean ± sd (min–max); paper: 1767.6 open loop, 334.1 corrected (mm^3)\n", res.size());
  for (const ExperimentBuild b : res.front().shown) {
    s += formatText("\n%s\n", experimentBuildName(b));
    for (const Quantity& q : kQuantities)
      s += formatText("  %-42s %s\n", q.label,
                      formatSeedStats(seedStats(values(res, b, q, top)), q.scale, q.decimals).c_str());
  }
  return s;
}

nlohmann::json experimentSeedsJson(const ExperimentConfig& cfg, const std::vector<ExperimentResult>& res) {
  requireResults(res);
  const double top = cfg.layers * ExperimentConfig::kLayerHeight;
  nlohmann::json j = {{"units", {{"length", "m"}, {"volume", "m^3"}}}, {"first_seed", cfg.seed}, {"seeds", res.size()}};
  for (const ExperimentBuild b : res.front().shown) {
    nlohmann::json jb;
    for (const Quantity& q : kQuantities) {
      const std::vector<double> v = values(res, b, q, top);
      const SeedStats st = seedStats(v);
      jb[q.key] = {{"values", v}, {"mean", st.mean}, {"sd", st.sd}, {"min", st.min}, {"max", st.max}};
    }
    j[experimentBuildName(b)] = jb;
  }
  return j;
}

}  // namespace laam
