// A dense grid of approximate closest reference points: one lookup per query instead of a hash
// grid search, for the many short ICP runs of the multi-start refinement. Exact answers still
// come from a NeighbourSearch (the final ICP and every reported fitness).
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"

namespace evorec::geometry {

class ClosestPointGrid {
 public:
  ClosestPointGrid() = default;
  /// Cells of `cell` metres over the points' bounding box grown by `pad` on every side; every
  /// cell holds the reference point nearest to its centre (propagated from the occupied cells,
  /// near-exact). A query outside the box uses the nearest cell of the box.
  ClosestPointGrid(const std::vector<Point>& points, double cell, double pad);
  /// Index of (approximately) the point nearest to `q`; -1 for an empty set.
  int Nearest(const Eigen::Vector3d& q) const {
    if (empty()) return -1;
    return At(Cell(q));
  }
  /// Nearest(pose * q) for every q of `queries`, into `out` (resized): the same answers, with
  /// the cell lookups of many queries in flight at once (a pass is bound by their latency).
  void NearestAll(const Pose& pose, const std::vector<Point>& queries,
                  std::vector<int32_t>& out) const;
  /// The grid as a device takes it: the corner of cell (0, 0, 0), 1 / cell and the cells per
  /// axis; every cell's point index (-1 for none, x fastest) appended to `cells`.
  void Export(float origin[3], float& inv_cell, int dims[3], std::vector<int32_t>& cells) const;
  bool empty() const { return index_.empty() && narrow_.empty(); }
  size_t cells() const { return std::max(index_.size(), narrow_.size()); }

 private:
  static constexpr uint16_t kNone16 = 0xffff;
  static int Clamp(double v, int n) {
    if (!(v > 0)) return 0;
    return v >= double(n - 1) ? n - 1 : int(v);
  }
  size_t Cell(const Eigen::Vector3d& q) const {
    const Eigen::Vector3d g = (q - origin_) * inv_cell_;
    const int x = Clamp(g.x(), dims_[0]), y = Clamp(g.y(), dims_[1]), z = Clamp(g.z(), dims_[2]);
    return (size_t(z) * size_t(dims_[1]) + size_t(y)) * size_t(dims_[0]) + size_t(x);
  }
  int At(size_t cell) const {
    if (index_.empty()) return narrow_[cell] == kNone16 ? -1 : int(narrow_[cell]);
    return index_[cell];
  }
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double inv_cell_ = 1.0;
  int dims_[3] = {0, 0, 0};
  std::vector<int32_t> index_;
  /// index_ in 16 bits when the points are fewer than 65535 (a recognizer's references): half
  /// the cache footprint for the lookups of the multi-start ICP.
  std::vector<uint16_t> narrow_;
};

}  // namespace evorec::geometry
