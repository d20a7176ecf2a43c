// Sorted-by-cell index arrays plus a hash from cell key to range: compact and cache-friendly.
#include "detect/grid_index.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace evorec::detect {
namespace {
constexpr int64_t kAxisCells = int64_t(1) << 21;  // 21 bits per axis in the key
}

GridIndex::GridIndex(const std::vector<Point>& points, double cell) : points_(points) {
  const Bounds b = ComputeBounds(points);
  const double extent = b.Extent().maxCoeff();
  // Keys hold 21 bits per axis; keep a margin of cells on both sides for neighbour lookups.
  cell_ = std::max({cell, extent / double(kAxisCells / 2), 1e-9});
  origin_ = b.min - Eigen::Vector3d::Constant(2.0 * cell_);
  std::vector<uint64_t> keys(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    int64_t c[3];
    CellOf(points[i].cast<double>(), c);
    keys[i] = Key(c[0], c[1], c[2]);
    for (int a = 0; a < 3; ++a) lo_[a] = std::min(lo_[a], c[a]), hi_[a] = std::max(hi_[a], c[a]);
  }
  order_.resize(points.size());
  std::iota(order_.begin(), order_.end(), 0);
  std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) { return keys[a] < keys[b]; });
  cells_.reserve(points.size() / 4 + 1);
  for (size_t i = 0; i < order_.size();) {
    size_t j = i;
    while (j < order_.size() && keys[order_[j]] == keys[order_[i]]) ++j;
    cells_[keys[order_[i]]] = {uint32_t(i), uint32_t(j)};
    i = j;
  }
}

bool GridIndex::CellOf(const Eigen::Vector3d& q, int64_t c[3]) const {
  bool inside = true;
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor((q[a] - origin_[a]) / cell_);
    // Clamp far-away queries instead of overflowing the integer conversion.
    if (!(f >= 0.0)) inside = false, c[a] = -1;
    else if (f >= double(kAxisCells)) inside = false, c[a] = kAxisCells;
    else c[a] = int64_t(f);
  }
  return inside;
}

uint64_t GridIndex::Key(int64_t x, int64_t y, int64_t z) {
  return uint64_t(x) | (uint64_t(y) << 21) | (uint64_t(z) << 42);
}

const std::pair<uint32_t, uint32_t>* GridIndex::Cell(int64_t x, int64_t y, int64_t z) const {
  if (x < 0 || y < 0 || z < 0 || x >= kAxisCells || y >= kAxisCells || z >= kAxisCells)
    return nullptr;
  auto it = cells_.find(Key(x, y, z));
  return it == cells_.end() ? nullptr : &it->second;
}

int GridIndex::Nearest(const Eigen::Vector3d& q, double max_dist, double* dist2) const {
  int64_t c[3];
  CellOf(q, c);
  double best = max_dist * max_dist;
  int found = -1;
  for (int64_t dx = -1; dx <= 1; ++dx)
    for (int64_t dy = -1; dy <= 1; ++dy)
      for (int64_t dz = -1; dz <= 1; ++dz) {
        const auto* r = Cell(c[0] + dx, c[1] + dy, c[2] + dz);
        if (!r) continue;
        for (uint32_t k = r->first; k < r->second; ++k) {
          const int i = order_[k];
          const double d = (points_[i].cast<double>() - q).squaredNorm();
          if (d <= best) best = d, found = i;
        }
      }
  if (dist2) *dist2 = best;
  return found;
}

void GridIndex::Radius(const Eigen::Vector3d& q, double radius, std::vector<int>& out) const {
  out.clear();
  int64_t c[3];
  CellOf(q, c);
  const int64_t n = int64_t(std::ceil(radius / cell_));
  const double r2 = radius * radius;
  for (int64_t dx = -n; dx <= n; ++dx)
    for (int64_t dy = -n; dy <= n; ++dy)
      for (int64_t dz = -n; dz <= n; ++dz) {
        const auto* r = Cell(c[0] + dx, c[1] + dy, c[2] + dz);
        if (!r) continue;
        for (uint32_t k = r->first; k < r->second; ++k) {
          const int i = order_[k];
          if ((points_[i].cast<double>() - q).squaredNorm() <= r2) out.push_back(i);
        }
      }
}

void GridIndex::Knn(const Eigen::Vector3d& q, int k, std::vector<std::pair<double, int>>& out,
                    int max_ring) const {
  out.clear();
  int64_t c[3];
  CellOf(q, c);
  // Beyond this ring there are no occupied cells at all.
  int64_t needed = 0;
  for (int a = 0; a < 3; ++a)
    needed = std::max({needed, std::abs(c[a] - lo_[a]), std::abs(c[a] - hi_[a])});
  max_ring = int(std::min<int64_t>(max_ring, needed));
  for (int ring = 0; ring <= max_ring; ++ring) {
    // Visit only the shell at Chebyshev distance `ring`.
    for (int64_t dx = -ring; dx <= ring; ++dx)
      for (int64_t dy = -ring; dy <= ring; ++dy) {
        const bool edge = std::abs(dx) == ring || std::abs(dy) == ring;
        const int64_t dz_step = edge ? 1 : std::max<int64_t>(1, 2 * ring);
        for (int64_t dz = -ring; dz <= ring; dz += dz_step) {
          const auto* r = Cell(c[0] + dx, c[1] + dy, c[2] + dz);
          if (!r) continue;
          for (uint32_t j = r->first; j < r->second; ++j) {
            const int i = order_[j];
            out.emplace_back((points_[i].cast<double>() - q).squaredNorm(), i);
          }
        }
      }
    if (int(out.size()) >= k) {
      // Partial selection keeps crowded cells (10 000 duplicates) linear per query.
      std::nth_element(out.begin(), out.begin() + (k - 1), out.end());
      std::sort(out.begin(), out.begin() + k);
      // Points not yet visited lie at least `ring * cell` away from q (distance to the shell).
      const double safe = double(ring) * cell_;
      if (out[k - 1].first <= safe * safe) {
        out.resize(k);
        return;
      }
    }
  }
  if (int(out.size()) > k) {
    std::nth_element(out.begin(), out.begin() + (k - 1), out.end());
    out.resize(k);
  }
  std::sort(out.begin(), out.end());
}

double MedianSpacing(const std::vector<Point>& points, size_t samples) {
  const size_t n = points.size();
  if (n < 2) return 0.0;
  const double diag = std::max(ComputeBounds(points).Extent().norm(), 1e-9);
  double cell = diag / std::sqrt(double(n));
  const size_t step = std::max<size_t>(1, n / samples);
  std::vector<double> d;
  std::vector<std::pair<double, int>> nn;
  for (int attempt = 0; attempt < 8; ++attempt, cell *= 4.0) {
    GridIndex grid(points, cell);
    d.clear();
    size_t missing = 0;
    for (size_t i = 0; i < n; i += step) {
      grid.Knn(points[i].cast<double>(), 2, nn, 2);
      if (nn.size() < 2) ++missing;
      else d.push_back(std::sqrt(nn[1].first));
    }
    if (missing * 10 <= d.size() + missing && !d.empty()) break;
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

}  // namespace evorec::detect
