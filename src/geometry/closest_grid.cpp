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
  // Cell centres per axis (the same doubles as origin + (i + 0.5) * cell).
  std::vector<double> centre[3];
  for (int a = 0; a < 3; ++a) {
    centre[a].resize(size_t(dims_[a]));
    for (int i = 0; i < dims_[a]; ++i) centre[a][size_t(i)] = origin_[a] + (i + 0.5) * cell;
  }
  auto at = [&](int x, int y, int z) {
    return (size_t(z) * size_t(dims_[1]) + size_t(y)) * size_t(dims_[0]) + size_t(x);
  };
  auto d2 = [&](int x, int y, int z, const Eigen::Vector3d& p) {
    return float(
        (Eigen::Vector3d(centre[0][size_t(x)], centre[1][size_t(y)], centre[2][size_t(z)]) - p)
            .squaredNorm());
  };
  // Cells whose point changed, with their coordinates (x | y << 20 | z << 40: no division to
  // recover them), first in first out over a growing vector.
  std::vector<uint64_t> queue;
  auto push = [&](size_t c, int x, int y, int z) {
    queue.push_back(uint64_t(c) | uint64_t(x) << 32 | uint64_t(y) << 41 | uint64_t(z) << 50);
  };
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = points[i].cast<double>();
    const Eigen::Vector3d g = (p - origin_) * inv_cell_;
    const int x = Clamp(g.x(), dims_[0]), y = Clamp(g.y(), dims_[1]), z = Clamp(g.z(), dims_[2]);
    const size_t c = at(x, y, z);
    const float d = d2(x, y, z, p);
    if (d < dist[c]) {
      if (index_[c] < 0) push(c, x, y, z);
      dist[c] = d;
      index_[c] = int32_t(i);
    }
  }
  // The 26 neighbours, z slowest and x fastest, as offsets into the cell array.
  const int64_t sy = dims_[0], sz = int64_t(dims_[0]) * dims_[1];
  int64_t offset[26];
  int k = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (dx || dy || dz) offset[k++] = dz * sz + dy * sy + dx;
  // Propagate: a cell adopts a neighbour's point when that point is nearer to its centre.
  for (size_t head = 0; head < queue.size(); ++head) {
    const uint64_t e = queue[head];
    const size_t c = size_t(e & 0xffffffffu);
    const int x = int(e >> 32 & 0x1ff), y = int(e >> 41 & 0x1ff), z = int(e >> 50 & 0x1ff);
    const int j = index_[c];
    const Eigen::Vector3d p = points[size_t(j)].cast<double>();
    const bool inside =
        x > 0 && y > 0 && z > 0 && x + 1 < dims_[0] && y + 1 < dims_[1] && z + 1 < dims_[2];
    k = 0;
    for (int dz = -1; dz <= 1; ++dz) {
      const int nz = z + dz;
      for (int dy = -1; dy <= 1; ++dy) {
        const int ny = y + dy;
        for (int dx = -1; dx <= 1; ++dx) {
          if (!(dx || dy || dz)) continue;
          const int nx = x + dx;
          const int64_t off = offset[k++];
          if (!inside &&
              (nz < 0 || nz >= dims_[2] || ny < 0 || ny >= dims_[1] || nx < 0 || nx >= dims_[0]))
            continue;
          const size_t m = size_t(int64_t(c) + off);
          if (index_[m] == j) continue;
          const float d = d2(nx, ny, nz, p);
          if (d < dist[m]) {
            dist[m] = d;
            index_[m] = j;
            push(m, nx, ny, nz);
          }
        }
      }
    }
  }
  if (points.size() < kNone16) {
    narrow_.resize(n);
    for (size_t c = 0; c < n; ++c) narrow_[c] = index_[c] < 0 ? kNone16 : uint16_t(index_[c]);
    index_ = {};
  }
}

void ClosestPointGrid::NearestAll(const Pose& pose, const std::vector<Point>& queries,
                                  std::vector<int32_t>& out) const {
  out.resize(queries.size());
  if (empty()) {
    std::fill(out.begin(), out.end(), -1);
    return;
  }
  // Cells first, then their points: the loads of the second loop do not wait on each other.
  for (size_t i = 0; i < queries.size(); ++i)
    out[i] = int32_t(Cell(pose * queries[i].cast<double>()));
  for (int32_t& v : out) v = At(size_t(v));
}

void ClosestPointGrid::Export(float origin[3], float& inv_cell, int dims[3],
                              std::vector<int32_t>& cells) const {
  for (int a = 0; a < 3; ++a) {
    origin[a] = float(origin_[a]);
    dims[a] = dims_[a];
  }
  inv_cell = float(inv_cell_);
  const size_t n = cells.size();
  if (!index_.empty()) {
    cells.insert(cells.end(), index_.begin(), index_.end());
    return;
  }
  cells.resize(n + narrow_.size());
  for (size_t i = 0; i < narrow_.size(); ++i)
    cells[n + i] = narrow_[i] == kNone16 ? -1 : int32_t(narrow_[i]);
}

}  // namespace evorec::geometry
