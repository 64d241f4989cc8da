#include "laam_correction/geometry/dbscan.hpp"

#include <nanoflann.hpp>

#include <stdexcept>

namespace laam {
namespace {

// nanoflann's dataset interface over the projected points.
struct PointAdaptor {
  const std::vector<Point2>& pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }  // let nanoflann compute it
};

}  // namespace

std::vector<int> DbscanResult::members(int cluster, bool core_only) const {
  std::vector<int> idx;
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == cluster && (!core_only || kinds[i] == PointKind::Core)) idx.push_back(static_cast<int>(i));
  return idx;
}

DbscanResult dbscan(const std::vector<Point2>& points, const DbscanParams& params) {
  if (!(params.eps > 0.0)) throw std::invalid_argument("DBSCAN eps must be > 0 m");
  if (params.min_pts < 1) throw std::invalid_argument("DBSCAN min_pts must be >= 1");
  const std::size_t n = points.size();
  DbscanResult r;
  r.labels.assign(n, DbscanResult::kNoise);
  r.kinds.assign(n, PointKind::Noise);
  if (n == 0) return r;

  // nanoflann's 2D KD-tree: 2-3x faster than PCL's FLANN wrapper for these fixed-radius
  // queries, which dominate a correction layer (docs/benchmarks.md).
  const PointAdaptor adaptor{points};
  using Tree =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointAdaptor>, PointAdaptor, 2, int>;
  Tree tree(2, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();

  // Neighbourhoods once, so core status is known before expansion (textbook definition).
  // Neighbour order does not affect the labels: clusters are expanded one at a time, so a
  // shared border point always goes to the lowest-numbered cluster that reaches it.
  std::vector<std::vector<int>> nbrs(n);
  std::vector<std::pair<int, double>> found;
  nanoflann::SearchParams search;
  search.sorted = false;
  const double r2 = params.eps * params.eps;  // nanoflann's L2 works on squared distances
  for (std::size_t i = 0; i < n; ++i) {
    found.clear();
    tree.radiusSearch(points[i].data(), r2, found, search);
    nbrs[i].reserve(found.size());
    for (const auto& f : found) nbrs[i].push_back(f.first);
    if (static_cast<int>(nbrs[i].size()) >= params.min_pts) r.kinds[i] = PointKind::Core;
  }

  std::vector<int> stack;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (r.kinds[seed] != PointKind::Core || r.labels[seed] != DbscanResult::kNoise) continue;
    const int id = r.cluster_count++;
    r.labels[seed] = id;
    stack.assign(1, static_cast<int>(seed));
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      for (int q : nbrs[p]) {
        if (r.labels[q] != DbscanResult::kNoise) continue;
        r.labels[q] = id;
        if (r.kinds[q] == PointKind::Core)
          stack.push_back(q);
        else
          r.kinds[q] = PointKind::Border;
      }
    }
  }
  return r;
}

}  // namespace laam
