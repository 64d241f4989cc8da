#include "laam_correction/twin/synthetic_surface.hpp"

#include <cmath>
#include <random>

#include "laam_correction/geometry/section_query.hpp"

namespace laam {

Cloud::Ptr syntheticSurface(const SyntheticSurfaceParams& p) {
  std::mt19937 rng(p.seed);
  std::normal_distribution<double> noise(0.0, p.noise_sigma > 0 ? p.noise_sigma : 1.0);
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  Cloud::Ptr cloud(new Cloud);
  cloud->reserve(static_cast<std::size_t>(p.points_x) * p.points_y);
  for (int iy = 0; iy < p.points_y; ++iy)
    for (int ix = 0; ix < p.points_x; ++ix) {
      const double u = (ix + 0.5 + jitter(rng)) / p.points_x * 2.0 - 1.0;  // [-1, 1]
      const double v = (iy + 0.5 + jitter(rng)) / p.points_y * 2.0 - 1.0;
      const double x = 0.5 * p.size_x * u, y = 0.5 * p.size_y * v;
      double z = p.base_z + p.saddle * 0.5 * (u * u + v * v);
      for (const Bump& b : p.bumps) {
        const double r2 = (x - b.x) * (x - b.x) + (y - b.y) * (y - b.y);
        z += b.height * std::exp(-0.5 * r2 / (b.sigma * b.sigma));
      }
      if (p.noise_sigma > 0) z += noise(rng);
      cloud->push_back(pcl::PointXYZ(x, y, z));
    }
  cloud->width = cloud->size();
  cloud->height = 1;
  return cloud;
}

Cloud::Ptr syntheticSurface(const SyntheticSurfaceParams& params, const PolygonWithHoles& section) {
  Cloud::Ptr all = syntheticSurface(params);
  const SectionQuery inside(section);
  Cloud::Ptr cloud(new Cloud);
  cloud->reserve(all->size());
  for (const auto& p : all->points)
    if (inside.contains(p.x, p.y)) cloud->push_back(p);
  cloud->width = cloud->size();
  cloud->height = 1;
  return cloud;
}

}  // namespace laam
