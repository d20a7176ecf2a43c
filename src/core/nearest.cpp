// NearestIndex on nanoflann's kd-tree, with a result set that starts at the caller's bound.
#include "core/nearest.h"

#include <cmath>
#include <limits>
#include <nanoflann.hpp>

namespace evorec {
namespace {

/// nanoflann's view of the points.
struct Points {
  std::vector<Eigen::Vector3d> xyz;
  std::vector<int> ids;  // the caller's index of each point (non-finite ones are skipped)
  size_t kdtree_get_point_count() const { return xyz.size(); }
  double kdtree_get_pt(size_t i, size_t dim) const { return xyz[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

/// One nearest neighbour within a starting bound: the bound prunes every branch beyond it.
struct NearestResult {
  double worst;
  size_t index = std::numeric_limits<size_t>::max();
  double worstDist() const { return worst; }
  bool full() const { return true; }
  bool addPoint(double d2, size_t i) {
    if (d2 < worst) worst = d2, index = i;
    return true;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Points>,
                                                   Points, 3>;

}  // namespace

struct NearestIndex::Tree {
  Points points;
  std::unique_ptr<KdTree> kd;  // holds a reference to `points`: Tree itself never moves
};

NearestIndex::NearestIndex(const std::vector<Point>& points) : tree_(std::make_unique<Tree>()) {
  Points& p = tree_->points;
  p.xyz.reserve(points.size());
  p.ids.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;  // NaN would send the tree's split into a loop
    p.xyz.push_back(points[i].cast<double>());
    p.ids.push_back(int(i));
  }
  // Leaves of <= 16 points: against 10, ~10 % faster far from the surface and ~5 % slower near
  // it on 4k-point objects (`evorec-bench nearest`).
  if (!p.xyz.empty())
    tree_->kd = std::make_unique<KdTree>(3, p, nanoflann::KDTreeSingleIndexAdaptorParams(16));
}

NearestIndex::~NearestIndex() = default;
NearestIndex::NearestIndex(NearestIndex&&) noexcept = default;
NearestIndex& NearestIndex::operator=(NearestIndex&&) noexcept = default;

int NearestIndex::Nearest(const Eigen::Vector3d& q, double* dist2, double max_dist) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Strictly below the bound's successor: a point exactly at max_dist is still found.
  NearestResult r{max_dist < 1e150 ? std::nextafter(max_dist * max_dist, kInf) : kInf};
  if (tree_ && tree_->kd && q.allFinite() && !(max_dist < 0))
    tree_->kd->findNeighbors(r, q.data(), {});
  const bool found = r.index != std::numeric_limits<size_t>::max();
  if (dist2) *dist2 = found ? r.worst : kInf;
  return found ? tree_->points.ids[r.index] : -1;
}

}  // namespace evorec
