// Points copied in cell order plus a dense cell array (or a hash from cell key to range for
// sparse extents): compact and cache-friendly.
#include "detect/grid_index.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace evorec::detect {
namespace {
constexpr int64_t kAxisCells = int64_t(1) << 21;  // 21 bits per axis in the key
constexpr int64_t kDenseCells = int64_t(1) << 22;  // dense arrays up to max(this, 8 x points)
}

GridIndex::GridIndex(const std::vector<Point>& points, double cell) {
  const Bounds b = ComputeBounds(points);
  const double extent = b.Extent().maxCoeff();
  // Keys hold 21 bits per axis; keep a margin of cells on both sides for neighbour lookups.
  cell_ = std::max({cell, extent / double(kAxisCells / 2), 1e-9});
  origin_ = b.min - Eigen::Vector3d::Constant(2.0 * cell_);
  const size_t n = points.size();
  std::vector<std::array<int64_t, 3>> coords(n);
  for (size_t i = 0; i < n; ++i) {
    int64_t* c = coords[i].data();
    CellOf(points[i].cast<double>(), c);
    for (int a = 0; a < 3; ++a) lo_[a] = std::min(lo_[a], c[a]), hi_[a] = std::max(hi_[a], c[a]);
  }
  order_.resize(n);
  if (n > 0) {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) dims_[a] = hi_[a] - lo_[a] + 1, cells *= double(dims_[a]);
    dense_ = cells <= double(std::max<int64_t>(kDenseCells, 8 * int64_t(n)));
  }
  if (dense_) {
    // Counting sort by cell: stable, so a cell's points keep ascending indices.
    const size_t cells = size_t(dims_[0] * dims_[1] * dims_[2]);
    std::vector<uint32_t> lin(n);
    start_.assign(cells + 1, 0);
    for (size_t i = 0; i < n; ++i) {
      const auto& c = coords[i];
      lin[i] = uint32_t(((c[0] - lo_[0]) * dims_[1] + (c[1] - lo_[1])) * dims_[2] + (c[2] - lo_[2]));
      ++start_[lin[i] + 1];
    }
    for (size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < n; ++i) order_[fill[lin[i]]++] = int(i);
  } else {
    std::vector<uint64_t> keys(n);
    for (size_t i = 0; i < n; ++i) keys[i] = Key(coords[i][0], coords[i][1], coords[i][2]);
    std::iota(order_.begin(), order_.end(), 0);
    std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) { return keys[a] < keys[b]; });
    cells_.reserve(n / 4 + 1);
    for (size_t i = 0; i < n;) {
      size_t j = i;
      while (j < n && keys[order_[j]] == keys[order_[i]]) ++j;
      cells_[keys[order_[i]]] = {uint32_t(i), uint32_t(j)};
      i = j;
    }
  }
  xs_.resize(n), ys_.resize(n), zs_.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const Point& p = points[size_t(order_[k])];
    xs_[k] = p[0], ys_[k] = p[1], zs_[k] = p[2];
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

bool GridIndex::Box(const Eigen::Vector3d& q, double r, int64_t lo[3], int64_t hi[3]) const {
  // A hair wider than q +- r: a point on the sphere must not fall off by rounding.
  const double pad = r * (1.0 + 1e-9) + 1e-12;
  for (int a = 0; a < 3; ++a) {
    double f0 = std::floor((q[a] - pad - origin_[a]) / cell_);
    double f1 = std::floor((q[a] + pad - origin_[a]) / cell_);
    f0 = std::max(f0, double(lo_[a]));
    f1 = std::min(f1, double(hi_[a]));
    if (!(f0 <= f1)) return false;  // also NaN
    lo[a] = int64_t(f0), hi[a] = int64_t(f1);
  }
  return true;
}

uint64_t GridIndex::Key(int64_t x, int64_t y, int64_t z) {
  return uint64_t(x) | (uint64_t(y) << 21) | (uint64_t(z) << 42);
}

std::pair<uint32_t, uint32_t> GridIndex::Range(int64_t x, int64_t y, int64_t z) const {
  if (x < lo_[0] || y < lo_[1] || z < lo_[2] || x > hi_[0] || y > hi_[1] || z > hi_[2]) return {0, 0};
  if (dense_) {
    const size_t c = size_t(((x - lo_[0]) * dims_[1] + (y - lo_[1])) * dims_[2] + (z - lo_[2]));
    return {start_[c], start_[c + 1]};
  }
  auto it = cells_.find(Key(x, y, z));
  return it == cells_.end() ? std::pair<uint32_t, uint32_t>{0, 0} : it->second;
}

int GridIndex::Nearest(const Eigen::Vector3d& q, double max_dist, double* dist2) const {
  double best = max_dist * max_dist;
  int found = -1;
  int64_t lo[3], hi[3];
  if (Box(q, max_dist, lo, hi))
    VisitRuns(lo, hi, [&](uint32_t b, uint32_t e) {
      for (uint32_t k = b; k < e; ++k) {
        const double d = (At(k).cast<double>() - q).squaredNorm();
        if (d <= best) best = d, found = order_[k];
      }
    });
  if (dist2) *dist2 = best;
  return found;
}

void GridIndex::Radius(const Eigen::Vector3d& q, double radius, std::vector<int>& out) const {
  out.clear();
  ForEachWithin(q, radius, [&](int i, double) { out.push_back(i); });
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
          const auto r = Range(c[0] + dx, c[1] + dy, c[2] + dz);
          for (uint32_t j = r.first; j < r.second; ++j)
            out.emplace_back((At(j).cast<double>() - q).squaredNorm(), order_[j]);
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
