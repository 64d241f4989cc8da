#include "laam_correction/cell/part_suite.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "laam_correction/cad/nominal_paths.hpp"
#include "laam_correction/cad/part_nominal.hpp"
#include "laam_correction/cad/stl_shapes.hpp"

namespace laam {

std::vector<SuitePart> suiteParts(double height) {
  if (!(height > 0)) throw std::invalid_argument("suiteParts: height must be > 0 m");
  const double s = 0.030;
  char mm[32];
  std::snprintf(mm, sizeof mm, "%.1f mm", height * 1e3);
  const std::string t = std::string(", ") + mm + " tall";
  return {
      {"block", "30 x 30 mm block" + t, boxMesh(s, s, height)},
      {"square_hole", "30 x 30 mm, 10 x 10 mm square through-hole" + t, holedBlockMesh(s, s, height, 0.010, 0.010)},
      {"round_hole", "30 x 30 mm, 10 mm round through-hole" + t, roundHoledBlockMesh(s, s, height, 0.010)},
      {"l_shape", "L: 30 x 30 mm minus a 15 x 15 mm quadrant" + t, lBlockMesh(s, s, height, 0.015, 0.015)},
      {"taper", "tapered 30 x 30 -> 18 x 18 mm" + t, taperedBlockMesh(s, s, height, 0.6)},
      {"thin_wall", "thin wall 30 x 2 mm (two tracks)" + t, boxMesh(s, 0.002, height), 0.0004},
      {"cylinder", "cylinder 24 mm diameter" + t, cylinderMesh(0.024, height)},
  };
}

double SuitePartResult::meanOpenLoop() const {
  double sum = 0;
  for (const auto& r : seeds) sum += r.open_loop;
  return seeds.empty() ? 0.0 : sum / seeds.size();
}

double SuitePartResult::meanCorrected() const {
  double sum = 0;
  for (const auto& r : seeds) sum += r.corrected;
  return seeds.empty() ? 0.0 : sum / seeds.size();
}

SuitePartResult runSuitePart(const SuiteConfig& config, const SuitePart& part, const BuildObserver& obs) {
  if (config.seeds.empty()) throw std::invalid_argument("the suite needs at least one seed");
  if (config.corrected == ExperimentBuild::OpenLoop)
    throw std::invalid_argument("the suite's corrected build must be a corrected one");
  const auto mesh = std::make_shared<const PartMesh>(part.soup);
  if (std::abs(mesh->min().z()) > 1e-9) throw std::invalid_argument(part.name + ": the part's bottom must be at z = 0");
  const double h = ExperimentConfig::kLayerHeight;
  SuitePartResult out;
  out.name = part.name;
  out.description = part.description;
  out.nominal_height = mesh->max().z();
  ExperimentConfig cfg = config.experiment;
  if (part.edge_margin >= 0) cfg.edge_margin = part.edge_margin;
  cfg.layers = nominalLayerCount(*mesh, h);
  cfg.per_cycle = config.per_cycle;
  const NominalSurface nominal = nominalTopSurface(*mesh, h);
  for (const std::uint32_t seed : config.seeds) {
    cfg.seed = seed;
    SuiteSeedRun r;
    r.seed = seed;
    for (const ExperimentBuild b : {ExperimentBuild::OpenLoop, config.corrected}) {
      BuildSpec spec = experimentSpec(cfg, b);
      spec.section_at = partSections(mesh);  // the section each layer is laid at, as on the cell
      ExperimentRun run = runOnTwin(cfg, spec, nominal, obs);
      const bool open = b == ExperimentBuild::OpenLoop;
      (open ? r.open_loop : r.corrected) = run.volume_error;
      (open ? r.open_height : r.corrected_height) = run.outcome.final_height;
      if (!open) {
        r.correction_layers = run.outcome.correction_layers;
        for (const auto& c : run.outcome.cycles) r.corrected_cycles += c.corrected ? 1 : 0;
      }
      if (seed == config.seeds.front()) (open ? out.open_map : out.corrected_map) = std::move(run.final_map);
    }
    out.seeds.push_back(r);
  }
  return out;
}

std::string formatSuiteTable(const std::vector<SuitePartResult>& results) {
  std::ostringstream t;
  char line[512];
  t << "| part | seeds | open loop (mm^3) | corrected (mm^3) | corrected / open | per seed: open / corrected (mm^3) "
       "| correction layers |\n| --- | --- | --- | --- | --- | --- | --- |\n";
  double ratio_sum = 0, open_sum = 0, corr_sum = 0;
  for (const auto& p : results) {
    const double o = p.meanOpenLoop(), c = p.meanCorrected();
    std::string per, layers;
    for (const auto& r : p.seeds) {
      std::snprintf(line, sizeof line, "%s%.1f / %.1f", per.empty() ? "" : ", ", r.open_loop * 1e9, r.corrected * 1e9);
      per += line;
      layers += (layers.empty() ? "" : ", ") + std::to_string(r.correction_layers);
    }
    std::snprintf(line, sizeof line, "| %s | %zu | %.1f | %.1f | %.2f | %s | %s |\n", p.name.c_str(), p.seeds.size(),
                  o * 1e9, c * 1e9, o > 0 ? c / o : 0.0, per.c_str(), layers.c_str());
    t << line;
    ratio_sum += o > 0 ? c / o : 0.0;
    open_sum += o;
    corr_sum += c;
  }
  if (!results.empty()) {
    const double n = results.size();
    std::snprintf(line, sizeof line, "| **mean over the suite** | | %.1f | %.1f | %.2f | | |\n", open_sum / n * 1e9,
                  corr_sum / n * 1e9, ratio_sum / n);
    t << line;
  }
  return t.str();
}

}  // namespace laam
