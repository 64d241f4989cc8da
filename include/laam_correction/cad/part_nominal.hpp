// The nominal top surface of a CAD part as a height function, for the integrated absolute volume
// error of a build (paper Sec. 4.2) on parts whose cross-section changes with height.
#pragma once

#include "laam_correction/cad/stl_slicer.hpp"
#include "laam_correction/twin/deposition_twin.hpp"

namespace laam {

/// z_nom(x, y) = the top of the highest layer k (of height layer_height, counted from the
/// part's bottom) whose mid-height cross-section contains (x, y); z_base where none does. Exact
/// for prismatic parts and layer-wise for tapers, holes and steps - what a layer-by-layer build
/// can make. Throws std::invalid_argument for layer_height <= 0.
NominalSurface nominalTopSurface(const PartMesh& part, double layer_height, double z_base = 0.0);

}  // namespace laam
