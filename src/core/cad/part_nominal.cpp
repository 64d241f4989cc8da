#include "laam_correction/cad/part_nominal.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>

#include "laam_correction/geometry/section_query.hpp"

namespace laam {

NominalSurface nominalTopSurface(const PartMesh& part, double layer_height, double z_base) {
  if (!(layer_height > 0)) throw std::invalid_argument("nominalTopSurface: layer height must be > 0 m");
  const double bottom = part.min().z(), top = part.max().z();
  const int layers = static_cast<int>(std::lround((top - bottom) / layer_height));
  struct Layer {
    double top;
    std::shared_ptr<SectionQuery> query;
    double x0, y0, x1, y1;  // bounding box: most cells are rejected without a polygon test
  };
  auto stack = std::make_shared<std::vector<Layer>>();
  for (int k = layers - 1; k >= 0; --k) {  // highest first: the first hit is the answer
    const auto section = part.slice(bottom + (k + 0.5) * layer_height);
    if (section.empty()) continue;
    Layer l{bottom + (k + 1) * layer_height, std::make_shared<SectionQuery>(section), 1e300, 1e300, -1e300, -1e300};
    for (const auto& p : section)
      for (const auto& v : p.outer.vertices) {
        l.x0 = std::min(l.x0, v.x());
        l.y0 = std::min(l.y0, v.y());
        l.x1 = std::max(l.x1, v.x());
        l.y1 = std::max(l.y1, v.y());
      }
    stack->push_back(std::move(l));
  }
  return [stack, z_base](double x, double y) {
    for (const Layer& l : *stack)
      if (x >= l.x0 && x <= l.x1 && y >= l.y0 && y <= l.y1 && l.query->contains(x, y)) return l.top;
    return z_base;
  };
}

std::function<std::vector<PolygonWithHoles>(double z)> partSections(std::shared_ptr<const PartMesh> part) {
  if (!part) throw std::invalid_argument("partSections: no part");
  return [part](double z) {
    SliceOptions o;
    o.side = SliceSide::Below;
    return part->slice(z, o);
  };
}

}  // namespace laam
