#include "core/nearest.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace evorec {

NearestIndex::NearestIndex(const std::vector<Point>& points, double cell) {
  points_.reserve(points.size());
  for (const Point& p : points) points_.push_back(p.cast<double>());
  if (points_.empty()) return;
  const Bounds b = ComputeBounds(points);
  const Eigen::Vector3d ext = b.Extent().cwiseMax(1e-9);
  if (cell <= 0.0) {
    // A surface of n samples over a box of area ~ 2(xy+yz+zx): ~4 points per occupied cell.
    const double area = 2.0 * (ext.x() * ext.y() + ext.y() * ext.z() + ext.z() * ext.x());
    cell = std::sqrt(4.0 * area / double(points_.size()));
  }
  // Never more than ~2^20 cells per axis, so keys cannot overflow and far outliers stay cheap.
  cell_ = std::max({cell, ext.maxCoeff() / 1048576.0, 1e-9});
  origin_ = b.min;
  for (int a = 0; a < 3; ++a) dims_[a] = int(std::floor(ext[a] / cell_)) + 1;
  for (size_t i = 0; i < points_.size(); ++i) {
    const Eigen::Vector3d g = (points_[i] - origin_) / cell_;
    cells_[Key(int64_t(g.x()), int64_t(g.y()), int64_t(g.z()))].push_back(int(i));
  }
}

int64_t NearestIndex::Key(int64_t x, int64_t y, int64_t z) const {
  return (x * int64_t(dims_.y()) + y) * int64_t(dims_.z()) + z;
}

int NearestIndex::Nearest(const Eigen::Vector3d& q, double* dist2, double max_dist) const {
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  if (points_.empty()) {
    if (dist2) *dist2 = best_d2;
    return best;
  }
  const Eigen::Vector3d g = (q - origin_) / cell_;
  int64_t c[3];
  for (int a = 0; a < 3; ++a)
    c[a] = int64_t(std::clamp(std::floor(g[a]), -1.0, double(dims_[a])));
  // Distance from q to the grid box: rings closer than that are empty.
  const int max_ring = std::max({dims_.x(), dims_.y(), dims_.z()}) + 1;
  for (int r = 0; r <= max_ring; ++r) {
    // Every point in ring r is at least (r - 1) cells away from q.
    const double ring_min = std::max(0, r - 1) * cell_;
    if (ring_min * ring_min > best_d2 || ring_min > max_dist) break;
    for (int64_t x = c[0] - r; x <= c[0] + r; ++x) {
      if (x < 0 || x >= dims_.x()) continue;
      for (int64_t y = c[1] - r; y <= c[1] + r; ++y) {
        if (y < 0 || y >= dims_.y()) continue;
        const bool x_or_y_edge = std::abs(x - c[0]) == r || std::abs(y - c[1]) == r;
        // Inside the ring's x/y square only the two z caps belong to the shell.
        const int64_t z_step = (x_or_y_edge || r == 0) ? 1 : 2 * int64_t(r);
        for (int64_t z = c[2] - r; z <= c[2] + r; z += z_step) {
          if (z < 0 || z >= dims_.z()) continue;
          auto it = cells_.find(Key(x, y, z));
          if (it == cells_.end()) continue;
          for (int i : it->second) {
            const double d2 = (points_[i] - q).squaredNorm();
            if (d2 < best_d2) best_d2 = d2, best = i;
          }
        }
      }
    }
  }
  if (best >= 0 && best_d2 > max_dist * max_dist) best = -1;
  if (dist2) *dist2 = best_d2;
  return best;
}

}  // namespace evorec
