// Deposition-twin parameters shared by the twin tests.
#pragma once

#include "laam_correction/deposition_twin.hpp"

namespace laam_test {

// No heat accumulation and no flow noise: the deposit depends on time and place only.
inline laam::DepositionParams quietDeposition() {
  laam::DepositionParams p;
  p.heat_gain = 0.0;
  p.flow_noise = 0.0;
  return p;
}

}  // namespace laam_test
