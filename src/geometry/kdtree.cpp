// KdTree on nanoflann, with result sets that start at the caller's bound: the bound prunes every
// branch beyond it. Equal distances are offered to the result sets (nanoflann offers only points
// strictly nearer than worstDist()), so ties go by index as the interface promises.
#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>

#include "geometry/neighbours.h"

namespace evorec::geometry {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr size_t kNone = std::numeric_limits<size_t>::max();

/// nanoflann's view of the points.
struct Points {
  std::vector<Eigen::Vector3d> xyz;
  std::vector<int> ids;  // the caller's index of each point (non-finite ones are skipped)
  size_t kdtree_get_point_count() const { return xyz.size(); }
  double kdtree_get_pt(size_t i, size_t dim) const { return xyz[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

/// The squared bound that still admits a point exactly at `max_dist`.
double Bound2(double max_dist) {
  return max_dist < 1e150 ? std::nextafter(max_dist * max_dist, kInf) : kInf;
}

/// One nearest neighbour within a starting bound.
struct NearestResult {
  double worst;
  size_t index = kNone;
  double worstDist() const { return worst; }
  bool full() const { return true; }
  bool addPoint(double d2, size_t i) {
    if (d2 < worst) worst = d2, index = i;
    return true;
  }
};

/// The k best (by distance, then the caller's index) within a bound, kept sorted.
struct KnnResult {
  const std::vector<int>& ids;
  size_t k;
  double bound;
  std::vector<Neighbour> best;  // index holds the tree's slot until the end
  double worstDist() const {
    return best.size() < k ? bound : std::nextafter(best.back().dist2, kInf);
  }
  bool full() const { return best.size() >= k; }
  bool addPoint(double d2, size_t slot) {
    if (!(d2 < bound)) return true;
    const auto less = [&](const Neighbour& a, const Neighbour& b) {
      return a.dist2 < b.dist2 ||
             (a.dist2 == b.dist2 && ids[size_t(a.index)] < ids[size_t(b.index)]);
    };
    const Neighbour n{int(slot), d2};
    if (best.size() >= k && !less(n, best.back())) return true;
    best.insert(std::upper_bound(best.begin(), best.end(), n, less), n);
    if (best.size() > k) best.pop_back();
    return true;
  }
};

/// Every point strictly below a (squared, already nudged) bound.
struct RadiusResult {
  double bound;
  std::vector<Neighbour>& out;
  double worstDist() const { return bound; }
  bool full() const { return true; }
  bool addPoint(double d2, size_t slot) {
    if (d2 < bound) out.push_back({int(slot), d2});
    return true;
  }
};

using Tree3 =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Points>, Points, 3>;

}  // namespace

struct KdTree::Tree {
  Points points;
  std::unique_ptr<Tree3> kd;  // holds a reference to `points`: Tree itself never moves
};

KdTree::KdTree(const std::vector<Point>& points) : tree_(std::make_unique<Tree>()) {
  Points& p = tree_->points;
  p.xyz.reserve(points.size());
  p.ids.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;  // NaN would send the tree's split into a loop
    p.xyz.push_back(points[i].cast<double>());
    p.ids.push_back(int(i));
  }
  if (!p.xyz.empty())
    tree_->kd = std::make_unique<Tree3>(3, p, nanoflann::KDTreeSingleIndexAdaptorParams(16));
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

size_t KdTree::size() const { return tree_ ? tree_->points.xyz.size() : 0; }

int KdTree::Nearest(const Eigen::Vector3d& q, double* dist2, double max_dist) const {
  NearestResult r{Bound2(max_dist)};
  if (tree_ && tree_->kd && q.allFinite() && !(max_dist < 0))
    tree_->kd->findNeighbors(r, q.data(), {});
  const bool found = r.index != kNone;
  if (dist2) *dist2 = found ? r.worst : kInf;
  return found ? tree_->points.ids[r.index] : -1;
}

void KdTree::KNearest(const Eigen::Vector3d& q, size_t k, std::vector<Neighbour>& out,
                      double max_dist) const {
  out.clear();
  if (!tree_ || !tree_->kd || k == 0 || !q.allFinite() || max_dist < 0) return;
  KnnResult r{tree_->points.ids, k, Bound2(max_dist), {}};
  r.best.reserve(k + 1);
  tree_->kd->findNeighbors(r, q.data(), {});
  out = std::move(r.best);
  for (Neighbour& n : out) n.index = tree_->points.ids[size_t(n.index)];
}

void KdTree::Radius(const Eigen::Vector3d& q, double radius, std::vector<Neighbour>& out) const {
  out.clear();
  if (!tree_ || !tree_->kd || !q.allFinite() || !(radius >= 0)) return;
  RadiusResult r{Bound2(radius), out};
  tree_->kd->findNeighbors(r, q.data(), {});
  for (Neighbour& n : out) n.index = tree_->points.ids[size_t(n.index)];
  std::sort(out.begin(), out.end());
}

std::unique_ptr<NeighbourSearch> MakeNeighbourSearch(SearchKind kind,
                                                     const std::vector<Point>& points,
                                                     double cell) {
  if (kind == SearchKind::kGrid) return std::make_unique<GridSearch>(points, cell);
  return std::make_unique<KdTree>(points);
}

}  // namespace evorec::geometry
