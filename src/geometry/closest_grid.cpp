#include "geometry/closest_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace evorec::geometry {

ClosestPointGrid::ClosestPointGrid(const std::vector<Point>& points, double cell, double pad) {
  if (points.empty() || !(cell > 0)) return;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const Point& p : points) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  if (!lo.allFinite() || !hi.allFinite()) return;
  pad = std::max(0.0, pad);
  lo.array() -= pad;
  hi.array() += pad;
  // At most ~256 cells per axis: a coarser cell beats an unbounded grid.
  cell = std::max(cell, (hi - lo).maxCoeff() / 256.0);
  origin_ = lo;
  inv_cell_ = 1.0 / cell;
  for (int a = 0; a < 3; ++a) dims_[a] = std::max(1, int(std::ceil((hi[a] - lo[a]) * inv_cell_)));
  const size_t n = size_t(dims_[0]) * size_t(dims_[1]) * size_t(dims_[2]);
  index_.assign(n, -1);
  std::vector<float> dist(n, std::numeric_limits<float>::infinity());
  auto centre = [&](int x, int y, int z) {
    return Eigen::Vector3d(origin_.x() + (x + 0.5) * cell, origin_.y() + (y + 0.5) * cell,
                           origin_.z() + (z + 0.5) * cell);
  };
  auto at = [&](int x, int y, int z) {
    return (size_t(z) * size_t(dims_[1]) + size_t(y)) * size_t(dims_[0]) + size_t(x);
  };
  std::vector<int32_t> queue;  // cells whose point changed (FIFO over a growing vector)
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = points[i].cast<double>();
    const Eigen::Vector3d g = (p - origin_) * inv_cell_;
    const int x = Clamp(g.x(), dims_[0]), y = Clamp(g.y(), dims_[1]), z = Clamp(g.z(), dims_[2]);
    const size_t c = at(x, y, z);
    const float d = float((centre(x, y, z) - p).squaredNorm());
    if (d < dist[c]) {
      if (index_[c] < 0) queue.push_back(int32_t(c));
      dist[c] = d;
      index_[c] = int32_t(i);
    }
  }
  // Propagate: a cell adopts a neighbour's point when that point is nearer to its centre.
  for (size_t head = 0; head < queue.size(); ++head) {
    const size_t c = size_t(queue[head]);
    const int x = int(c % size_t(dims_[0]));
    const int y = int(c / size_t(dims_[0]) % size_t(dims_[1]));
    const int z = int(c / (size_t(dims_[0]) * size_t(dims_[1])));
    const int j = index_[c];
    const Eigen::Vector3d p = points[size_t(j)].cast<double>();
    for (int dz = -1; dz <= 1; ++dz) {
      const int nz = z + dz;
      if (nz < 0 || nz >= dims_[2]) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int ny = y + dy;
        if (ny < 0 || ny >= dims_[1]) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx;
          if (nx < 0 || nx >= dims_[0] || (dx == 0 && dy == 0 && dz == 0)) continue;
          const size_t m = at(nx, ny, nz);
          if (index_[m] == j) continue;
          const float d = float((centre(nx, ny, nz) - p).squaredNorm());
          if (d < dist[m]) {
            dist[m] = d;
            index_[m] = j;
            queue.push_back(int32_t(m));
          }
        }
      }
    }
  }
}

}  // namespace evorec::geometry
