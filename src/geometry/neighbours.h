// One neighbour-search interface over a fixed point set (nearest, k nearest, radius) with two
// implementations: a kd-tree (nanoflann; logarithmic near the surface and far from it) and a
// uniform grid (cheap to build, fastest for radius queries about the cell size). Both are exact
// and give the same answers; tests/geometry/neighbours_test.cpp checks both against brute force.
#pragma once
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/cloud.h"

namespace evorec::geometry {

/// One neighbour: its index in the indexed points and its squared distance to the query.
struct Neighbour {
  int index = -1;
  double dist2 = 0;
  bool operator<(const Neighbour& o) const {  ///< nearest first, ties by index
    return dist2 < o.dist2 || (dist2 == o.dist2 && index < o.index);
  }
};

/// Squared distance summed x, y, z (nanoflann's order): every implementation and the tests'
/// brute force agree to the bit.
inline double SquaredDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double dx = a.x() - b.x(), dy = a.y() - b.y(), dz = a.z() - b.z();
  return dx * dx + dy * dy + dz * dz;
}

/// Queries over the points given at construction (copied; non-finite points are left out).
/// Squared distances are computed in double. No bound on a query means an unbounded search.
class NeighbourSearch {
 public:
  static constexpr double kUnbounded = 1e300;
  virtual ~NeighbourSearch() = default;
  /// Index of the nearest point and its squared distance; -1 and an infinite distance when the
  /// set is empty or no point lies within `max_dist` (a point exactly at it is found), a bound
  /// that prunes the search and keeps such queries cheap.
  virtual int Nearest(const Eigen::Vector3d& q, double* dist2,
                      double max_dist = kUnbounded) const = 0;
  /// The (up to) k nearest points within `max_dist`, nearest first (ties by index).
  virtual void KNearest(const Eigen::Vector3d& q, size_t k, std::vector<Neighbour>& out,
                        double max_dist = kUnbounded) const = 0;
  /// Every point within `radius` of q (inclusive), nearest first (ties by index).
  virtual void Radius(const Eigen::Vector3d& q, double radius,
                      std::vector<Neighbour>& out) const = 0;
  /// Number of indexed (finite) points.
  virtual size_t size() const = 0;
};

/// nanoflann's kd-tree with leaves of <= 16 points: against 10, ~10 % faster far from the
/// surface and ~5 % slower near it on 4k-point objects (`evorec-bench nearest`).
class KdTree final : public NeighbourSearch {
 public:
  explicit KdTree(const std::vector<Point>& points);
  ~KdTree() override;
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;

  int Nearest(const Eigen::Vector3d& q, double* dist2, double max_dist = kUnbounded) const override;
  void KNearest(const Eigen::Vector3d& q, size_t k, std::vector<Neighbour>& out,
                double max_dist = kUnbounded) const override;
  void Radius(const Eigen::Vector3d& q, double radius, std::vector<Neighbour>& out) const override;
  size_t size() const override;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

/// A uniform grid of cubic cells (a dense cell array over the occupied box, or a hash of the
/// occupied cells when that box is large; points stored in cell order). Queries
/// grow rings of cells around the query's cell, clipped to the occupied box, until no unvisited
/// cell can hold a nearer point: exact for any bound, cost growing with distance / cell.
class GridSearch final : public NeighbourSearch {
 public:
  /// `cell` in metres; 0 picks one from the density (about `per_cell` points per occupied cell
  /// on a surface). A cell that would need more than 2^20 cells per axis is enlarged.
  explicit GridSearch(const std::vector<Point>& points, double cell = 0.0, double per_cell = 8.0);

  int Nearest(const Eigen::Vector3d& q, double* dist2, double max_dist = kUnbounded) const override;
  void KNearest(const Eigen::Vector3d& q, size_t k, std::vector<Neighbour>& out,
                double max_dist = kUnbounded) const override;
  void Radius(const Eigen::Vector3d& q, double radius, std::vector<Neighbour>& out) const override;
  size_t size() const override { return xs_.size(); }
  double cell() const { return cell_; }
  /// Whether the cells are a dense array over the occupied box (else a hash of occupied cells).
  bool dense() const { return dense_; }

 private:
  /// Calls fn(begin, end) for runs of slots covering the cells at Chebyshev ring `r` around `c`, clipped to
  /// the occupied box, except in cells whose every point lies farther from q than
  /// sqrt(bound()) (a squared distance that may only shrink meanwhile): a query that keeps only
  /// points within its bound sees the points it would keep, in the same order.
  template <typename Fn, typename Bound>
  void VisitRing(const Eigen::Vector3d& q, const int64_t c[3], int64_t r, Fn&& fn,
                 Bound&& bound) const;
  template <typename Fn>
  void VisitCell(int64_t x, int64_t y, int64_t z, Fn&& fn) const;
  /// VisitCell for z0..z1 in turn (one run of slots when dense). Both call fn(begin, end).
  template <typename Fn>
  void VisitColumn(int64_t x, int64_t y, int64_t z0, int64_t z1, Fn&& fn) const;
  /// Rings from the first that reaches the occupied box until `done(reach)` says no point
  /// beyond `reach` (metres) can matter or the box is covered (cells pruned by `bound`).
  template <typename Fn, typename Done, typename Bound>
  void GrowRings(const Eigen::Vector3d& q, Fn&& fn, Done&& done, Bound&& bound) const;
  /// A lower bound of |q[a] - p[a]| over the points p of cell `i` along axis `a` (0 inside).
  double Gap(const Eigen::Vector3d& q, int a, int64_t i) const;
  void CellOf(const Eigen::Vector3d& q, int64_t c[3]) const;
  /// Dense: the cell's position in start_ (x slowest, z fastest).
  int64_t Linear(int64_t x, int64_t y, int64_t z) const;

  double cell_ = 1.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  int64_t lo_[3] = {0, 0, 0}, hi_[3] = {-1, -1, -1};  ///< occupied cell range per axis
  Eigen::Vector3d P(uint32_t s) const { return {xs_[s], ys_[s], zs_[s]}; }
  std::vector<double> xs_, ys_, zs_;                  ///< points in cell order (slots), by axis
  std::vector<int> ids_;                              ///< slot -> the caller's index
  bool dense_ = false;
  int64_t dims_[3] = {0, 0, 0};  ///< hi_ - lo_ + 1
  std::vector<uint32_t> start_;  ///< dense: cell c holds slots [start_[c], start_[c + 1])
  std::unordered_map<uint64_t, std::pair<uint32_t, uint32_t>> cells_;  ///< sparse: key -> slots
};

enum class SearchKind { kKdTree, kGrid };

/// The implementation `kind` over `points` (`cell` only for the grid; 0 = from the density).
std::unique_ptr<NeighbourSearch> MakeNeighbourSearch(SearchKind kind,
                                                     const std::vector<Point>& points,
                                                     double cell = 0.0);

}  // namespace evorec::geometry
