// Step 10 (paper Sec. 2.3, fifth step): the layer count of the next build cycle.
//   Delta H_i = i*H_n - H_a,i
// The next cycle must bring the part to min((i+1)*H_n, H_total), so it needs
//   n_{i+1} = round((min((i+1)*H_n, H_total) - H_a,i) / h)
// layers. Rounding is to the nearest whole layer (half away from zero): a residual of less
// than half a layer is better left than over-corrected by a whole one. Never negative: a part
// that is already too tall gets 0 layers (material cannot be removed by deposition).
#pragma once

namespace laam {

/// Step 10's result: Delta H_i, the next cycle's target and n_{i+1}.
struct CycleUpdate {
  double height_error = 0.0;  // m, Delta H_i = i*H_n - H_a,i (positive: part too low)
  double target = 0.0;        // m, height the next cycle aims at
  int next_layers = 0;        // n_{i+1}
};

/// n_{i+1} after cycle i (1-based) from H_n, the measured H_a,i, h and H_total (m).
/// Throws std::invalid_argument for non-positive h or H_n.
CycleUpdate nextCycle(int cycle, double cycle_height, double actual_height, double layer_height, double total_height);

/// As nextCycle, but a part that is already above the next cycle's target (n_{i+1} would be 0
/// while the part is still more than h/2 below its height) aims at the first later cycle target
/// above it instead of ending the build there.
CycleUpdate nextCycleSkippingReached(int cycle, double cycle_height, double actual_height, double layer_height,
                                     double total_height);

}  // namespace laam
