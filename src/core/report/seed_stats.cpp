#include "laam_correction/report/seed_stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "laam_correction/report/text_format.hpp"

namespace laam {

SeedStats seedStats(const std::vector<double>& v) {
  if (v.empty()) throw std::invalid_argument("seed statistics: no values");
  for (double x : v)
    if (!std::isfinite(x)) throw std::invalid_argument("seed statistics: non-finite value");
  SeedStats s;
  s.n = v.size();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / double(s.n);
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = s.n > 1 ? std::sqrt(ss / double(s.n - 1)) : 0.0;
  const auto mm = std::minmax_element(v.begin(), v.end());
  s.min = *mm.first;
  s.max = *mm.second;
  return s;
}

std::string formatSeedStats(const SeedStats& s, double scale, int d) {
  return formatText("%.*f ± %.*f (%.*f–%.*f)", d, s.mean * scale, d, s.sd * scale, d, s.min * scale, d, s.max * scale);
}

}  // namespace laam
