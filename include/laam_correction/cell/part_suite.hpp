// The part suite (issue 17.4): seven parts with holes, a taper, an L, a thin wall and a round
// section, each built on the deposition twin open loop and with the correction, seed by seed,
// through the same runner the cell runs (runBuild, via runOnTwin and experimentSpec). The volume
// error is taken against the part's own nominal top surface (nominalTopSurface), over the whole
// simulated map. ROS-free; SI units (m, m^3).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "laam_correction/cad/stl_slicer.hpp"
#include "laam_correction/cell/experiment.hpp"

namespace laam {

/// One part of the suite: a short name (also its STL file's stem) and its mesh (m).
struct SuitePart {
  std::string name;         // "block", "square_hole", ...
  std::string description;  // one line for tables, millimetres
  TriangleSoup soup;        // m, part frame (bottom on z = 0)
  double edge_margin = -1;  // m, the planner's edge margin for this part; < 0: the config's. A
                            // part narrower than twice the margin leaves the planner no point
};

/// The seven parts, all `height` tall (m; default 6 mm = 12 layers of 0.5 mm): the 30 x 30 mm
/// block, the block with a 10 x 10 mm square hole, with a 10 mm round hole, an L (30 x 30 mm
/// minus a 15 x 15 mm quadrant), a block tapering from 30 to 18 mm, a 30 x 2 mm thin wall (two
/// tracks at the 1 mm hatch; planner edge margin 0.4 mm, as the default 1 mm would leave no point
/// of a 2 mm wall) and a 24 mm cylinder.
std::vector<SuitePart> suiteParts(double height = 0.006);

/// How the suite builds: the experiment's twin and strategy, the seeds and the cycle length.
struct SuiteConfig {
  ExperimentConfig experiment;  // twin, scan, strategy (its seed and layers are set per build)
  std::vector<std::uint32_t> seeds{1, 2, 3};
  int per_cycle = 4;                                      // layers per cycle (2 mm cycles, as issue 17 built its parts)
  ExperimentBuild corrected = ExperimentBuild::Strategy;  // the corrected build compared to the open loop
};

/// One seed of one part: the open loop and the corrected build (volume errors in m^3).
struct SuiteSeedRun {
  std::uint32_t seed = 0;
  double open_loop = 0.0, corrected = 0.0;           // m^3
  double open_height = 0.0, corrected_height = 0.0;  // m, final measured mean height
  int correction_layers = 0;
  int corrected_cycles = 0;  // cycles in which a correction was deposited
};

/// All seeds of one part; the final maps of the first seed are kept for the figure.
struct SuitePartResult {
  std::string name, description;
  double nominal_height = 0.0;  // m
  std::vector<SuiteSeedRun> seeds;
  HeightGrid open_map, corrected_map;  // first seed's final twin maps
  /// Mean over seeds of the open-loop and corrected volume errors (m^3).
  double meanOpenLoop() const;
  double meanCorrected() const;
};

/// Builds one part with every seed of the config, open loop and corrected. obs sees every build's
/// steps. Throws what runBuild throws (std::invalid_argument for a section the planner cannot take).
SuitePartResult runSuitePart(const SuiteConfig& config, const SuitePart& part, const BuildObserver& obs = {});

/// The suite's table (Markdown): per part the mean and per-seed errors (mm^3), the ratio
/// corrected / open loop, and the suite's mean ratio and mean errors on the last line.
std::string formatSuiteTable(const std::vector<SuitePartResult>& results);

}  // namespace laam
