// The nominal top surface of a CAD part as a height function, for the integrated absolute volume
// error of a build (paper Sec. 4.2) on parts whose cross-section changes with height.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "laam_correction/cad/stl_slicer.hpp"
#include "laam_correction/twin/deposition_twin.hpp"

namespace laam {

/// z_nom(x, y) = the top of the highest layer k (of height layer_height, counted from the
/// part's bottom) whose mid-height cross-section contains (x, y); z_base where none does. Exact
/// for prismatic parts and layer-wise for tapers, holes and steps - what a layer-by-layer build
/// can make. Throws std::invalid_argument for layer_height <= 0.
NominalSurface nominalTopSurface(const PartMesh& part, double layer_height, double z_base = 0.0);

/// The part's theoretical cross-section at height z (m) as the build runner asks for it
/// (BuildSpec::section_at): the material just below z, so a layer's mid-height gives the section
/// that layer is laid on and the part's top gives the top face's outline. The function shares
/// the part. Throws std::invalid_argument for a null part.
std::function<std::vector<PolygonWithHoles>(double z)> partSections(std::shared_ptr<const PartMesh> part);

}  // namespace laam
