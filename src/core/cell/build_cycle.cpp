#include "laam_correction/cell/build_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace laam {

CycleUpdate nextCycle(int cycle, double cycle_height, double actual_height, double layer_height, double total_height) {
  if (!(layer_height > 0.0)) throw std::invalid_argument("layer height h must be > 0 m");
  if (!(cycle_height > 0.0)) throw std::invalid_argument("cycle height H_n must be > 0 m");
  if (cycle < 1) throw std::invalid_argument("cycle index i starts at 1");
  if (!std::isfinite(actual_height) || !std::isfinite(total_height))
    throw std::invalid_argument("heights must be finite");
  CycleUpdate u;
  u.height_error = cycle * cycle_height - actual_height;
  u.target = std::min((cycle + 1) * cycle_height, total_height);
  const double layers = (u.target - actual_height) / layer_height;
  u.next_layers = std::max(0, static_cast<int>(std::lround(layers)));
  return u;
}

CycleUpdate nextCycleSkippingReached(int cycle, double cycle_height, double actual_height, double layer_height,
                                     double total_height) {
  CycleUpdate u = nextCycle(cycle, cycle_height, actual_height, layer_height, total_height);
  for (int k = cycle + 1; u.next_layers == 0 && actual_height < total_height - 0.5 * layer_height; ++k) {
    const CycleUpdate later = nextCycle(k, cycle_height, actual_height, layer_height, total_height);
    u.target = later.target;
    u.next_layers = later.next_layers;
    if (later.target >= total_height) break;
  }
  return u;
}

}  // namespace laam
