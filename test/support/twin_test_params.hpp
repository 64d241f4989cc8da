// Deposition-twin parameters shared by the twin tests.
#pragma once

#include "laam_correction/twin/deposition_twin.hpp"

namespace laam_test {

// No heat accumulation, no flow noise, no pool levelling and no capture floor: the deposit is the
// bare Gaussian footprint and depends on time and place only.
inline laam::DepositionParams quietDeposition() {
  laam::DepositionParams p;
  p.heat_gain = 0.0;
  p.flow_noise = 0.0;
  p.capture_depth = 0.0;
  p.pool_levelling_time = 0.0;
  return p;
}

}  // namespace laam_test
