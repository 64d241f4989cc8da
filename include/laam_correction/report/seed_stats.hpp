// Seeds as a distribution (laam_experiment --seeds): one value per seed summarised as mean,
// sample standard deviation, min and max. Units: whatever the values carry.
#pragma once

#include <string>
#include <vector>

namespace laam {

/// Summary of one quantity over seeds.
struct SeedStats {
  std::size_t n = 0;
  double mean = 0, sd = 0, min = 0, max = 0;  // sd: sample standard deviation (n - 1); 0 for n = 1
};

/// Throws std::invalid_argument for no values or a non-finite one.
SeedStats seedStats(const std::vector<double>& values);

/// "mean ± sd (min–max)" with the given scale and printf precision, e.g. 1e9 and 1 for mm^3.
std::string formatSeedStats(const SeedStats& s, double scale, int decimals);

}  // namespace laam
