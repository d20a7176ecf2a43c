// GridSearch: points sorted into cubic cells; a query grows Chebyshev rings of cells around its
// own cell (clipped to the occupied box) until the ring's inner distance passes the answer.
#include <immintrin.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include "geometry/neighbours.h"

namespace evorec::geometry {
namespace {

constexpr int64_t kAxisCells = int64_t(1) << 20;   // 21 bits per axis in a key
constexpr int64_t kDenseCells = int64_t(1) << 16;  // dense arrays up to max(this, 16 x points)
constexpr double kInf = std::numeric_limits<double>::infinity();

uint64_t Key(int64_t x, int64_t y, int64_t z) {
  return uint64_t(x) | uint64_t(y) << 21 | uint64_t(z) << 42;
}

// Value at quantile q (0..1) of one coordinate, rounded outwards (small clouds: min and max).
double Quantile(const std::vector<Eigen::Vector3d>& pts, int axis, double q) {
  std::vector<double> v(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) v[i] = pts[i][axis];
  const double pos = q * double(v.size() - 1);
  const size_t k = std::min(v.size() - 1, size_t(q < 0.5 ? std::floor(pos) : std::ceil(pos)));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

// A cell holding about `per_cell` points of a surface: the volume guess from the robust extent
// (2nd..98th percentile), corrected from the occupancy (points per cell grow like h^2).
double DensityCell(const std::vector<Eigen::Vector3d>& pts, double per_cell) {
  Eigen::Vector3d lo, hi;
  for (int a = 0; a < 3; ++a) lo[a] = Quantile(pts, a, 0.02), hi[a] = Quantile(pts, a, 0.98);
  Eigen::Vector3d ext = (hi - lo).cwiseMax(1e-12);
  ext = ext.cwiseMax(ext.maxCoeff() * 1e-3);  // flat or linear clouds
  double cell = std::cbrt(ext.prod() / double(pts.size()) * per_cell);
  std::vector<uint64_t> keys(pts.size());
  for (int iter = 0; iter < 3; ++iter) {
    for (size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector3d g = ((pts[i] - lo) / cell).array().floor();
      const Eigen::Vector3d c = g.cwiseMax(0.0).cwiseMin(double(kAxisCells - 1));
      keys[i] = Key(int64_t(c.x()), int64_t(c.y()), int64_t(c.z()));
    }
    std::sort(keys.begin(), keys.end());
    const double occupied = double(std::unique(keys.begin(), keys.end()) - keys.begin());
    const double avg = double(pts.size()) / occupied;
    if (std::abs(avg - per_cell) < 0.3 * per_cell) break;
    cell *= std::clamp(std::sqrt(per_cell / avg), 0.25, 4.0);
  }
  return cell;
}


// Nearest's step for one slot: the first of equally near points wins.
inline void Closer(double d, uint32_t s, double& best, int& arg) {
  if (d < best || (d == best && arg < 0)) best = d, arg = int(s);
}

// Closer() over the slots [b, e) four at a time (xyz: the slots' coordinates by axis); returns
// the first slot not visited. The lanes' distances are SquaredDistance's to the bit (the same
// subtractions, products and sums in the same order, no FMA), so only lanes within the best so
// far go through Closer, in slot order: the same answer as the scalar loop.
__attribute__((target("avx2"))) uint32_t NearestAvx2(const double* const xyz[3], uint32_t b,
                                                     uint32_t e, const Eigen::Vector3d& q,
                                                     double& best, int& arg) {
  const __m256d qx = _mm256_set1_pd(q.x()), qy = _mm256_set1_pd(q.y()), qz = _mm256_set1_pd(q.z());
  alignas(32) double d[4];
  for (; b + 4 <= e; b += 4) {
    const __m256d dx = _mm256_sub_pd(qx, _mm256_loadu_pd(xyz[0] + b));
    const __m256d dy = _mm256_sub_pd(qy, _mm256_loadu_pd(xyz[1] + b));
    const __m256d dz = _mm256_sub_pd(qz, _mm256_loadu_pd(xyz[2] + b));
    const __m256d d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                     _mm256_mul_pd(dz, dz));
    int m = _mm256_movemask_pd(_mm256_cmp_pd(d2, _mm256_set1_pd(best), _CMP_LE_OQ));
    if (!m) continue;
    _mm256_store_pd(d, d2);
    for (; m; m &= m - 1) {
      const int l = __builtin_ctz(unsigned(m));
      Closer(d[l], b + uint32_t(l), best, arg);
    }
  }
  return b;
}

}  // namespace

GridSearch::GridSearch(const std::vector<Point>& points, double cell, double per_cell) {
  std::vector<Eigen::Vector3d> pts;
  std::vector<int> ids;
  for (size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite()) pts.push_back(points[i].cast<double>()), ids.push_back(int(i));
  if (pts.empty()) return;
  Eigen::Vector3d lo = pts[0], hi = pts[0];
  for (const Eigen::Vector3d& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  origin_ = lo;
  cell_ = cell > 0 && std::isfinite(cell) ? cell : DensityCell(pts, per_cell);
  // Keys must not overflow, and the occupied box stays within a few cells per point (a far
  // outlier coarsens the grid rather than making queries walk empty space).
  const double extent = (hi - lo).maxCoeff();
  const double max_cells = std::max(4096.0, 64.0 * double(pts.size()));
  cell_ = std::max({cell_, extent / double(kAxisCells - 2), 1e-300});
  for (;;) {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) cells *= std::floor((hi[a] - lo[a]) / cell_) + 1.0;
    if (cells <= max_cells) break;
    cell_ *= 1.26;
  }
  std::vector<std::array<int64_t, 3>> coords(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    int64_t* c = coords[i].data();
    CellOf(pts[i], c);
    for (int a = 0; a < 3; ++a) lo_[a] = i ? std::min(lo_[a], c[a]) : c[a];
    for (int a = 0; a < 3; ++a) hi_[a] = i ? std::max(hi_[a], c[a]) : c[a];
  }
  double cells = 1.0;
  for (int a = 0; a < 3; ++a) dims_[a] = hi_[a] - lo_[a] + 1, cells *= double(dims_[a]);
  // A dense cell array (one offset per cell of the occupied box) when it stays small: a query
  // then reads each column of cells as one run of slots instead of hashing every cell.
  dense_ = cells <= double(std::max<int64_t>(kDenseCells, 16 * int64_t(pts.size())));
  std::vector<std::pair<uint64_t, uint32_t>> by_key(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const int64_t* c = coords[i].data();
    by_key[i] = {dense_ ? uint64_t(Linear(c[0], c[1], c[2])) : Key(c[0], c[1], c[2]), uint32_t(i)};
  }
  std::sort(by_key.begin(), by_key.end());  // by cell, then by index
  xs_.resize(pts.size()), ys_.resize(pts.size()), zs_.resize(pts.size());
  ids_.resize(pts.size());
  if (dense_) start_.assign(size_t(cells) + 1, 0);
  for (size_t s = 0; s < by_key.size(); ++s) {
    const Eigen::Vector3d& p = pts[by_key[s].second];
    xs_[s] = p.x(), ys_[s] = p.y(), zs_[s] = p.z();
    ids_[s] = ids[by_key[s].second];
    if (dense_) {
      ++start_[by_key[s].first + 1];
      continue;
    }
    if (s == 0 || by_key[s].first != by_key[s - 1].first)
      cells_[by_key[s].first] = {uint32_t(s), uint32_t(s)};
    cells_[by_key[s].first].second = uint32_t(s + 1);
  }
  for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
}

int64_t GridSearch::Linear(int64_t x, int64_t y, int64_t z) const {
  return ((x - lo_[0]) * dims_[1] + (y - lo_[1])) * dims_[2] + (z - lo_[2]);
}

void GridSearch::CellOf(const Eigen::Vector3d& q, int64_t c[3]) const {
  for (int a = 0; a < 3; ++a) {
    // Far outside the box: clamped far enough that rings still start beyond the box.
    const double g = std::floor((q[a] - origin_[a]) / cell_);
    c[a] = g < -4.0 * kAxisCells  ? -4 * kAxisCells
           : g > 4.0 * kAxisCells ? 4 * kAxisCells
                                  : int64_t(g);
  }
}

template <typename Fn>
void GridSearch::VisitCell(int64_t x, int64_t y, int64_t z, Fn&& fn) const {
  if (dense_) {
    const int64_t c = Linear(x, y, z);
    if (start_[size_t(c)] < start_[size_t(c) + 1]) fn(start_[size_t(c)], start_[size_t(c) + 1]);
    return;
  }
  const auto it = cells_.find(Key(x, y, z));
  if (it != cells_.end()) fn(it->second.first, it->second.second);
}

template <typename Fn>
void GridSearch::VisitColumn(int64_t x, int64_t y, int64_t z0, int64_t z1, Fn&& fn) const {
  if (!dense_) {
    for (int64_t z = z0; z <= z1; ++z) VisitCell(x, y, z, fn);
    return;
  }
  // The column's cells are consecutive: their slots are one run, in the same order.
  const int64_t c = Linear(x, y, z0);
  const uint32_t begin = start_[size_t(c)], end = start_[size_t(c + z1 - z0) + 1];
  if (begin < end) fn(begin, end);
}

double GridSearch::Gap(const Eigen::Vector3d& q, int a, int64_t i) const {
  // A point of cell i has floor((p - origin) / cell) == i; the margin covers the rounding of
  // that division and of these bounds.
  const double margin = 1e-7 * cell_;
  const double lo = origin_[a] + double(i) * cell_, hi = lo + cell_;
  return std::max(0.0, std::max(lo - q[a], q[a] - hi) - margin);
}

template <typename Fn, typename Bound>
void GridSearch::VisitRing(const Eigen::Vector3d& q, const int64_t c[3], int64_t r, Fn&& fn,
                           Bound&& bound) const {
  const int64_t x0 = std::max(lo_[0], c[0] - r), x1 = std::min(hi_[0], c[0] + r);
  const int64_t y0 = std::max(lo_[1], c[1] - r), y1 = std::min(hi_[1], c[1] + r);
  const int64_t z0 = std::max(lo_[2], c[2] - r), z1 = std::min(hi_[2], c[2] + r);
  if (z0 > z1) return;
  for (int64_t x = x0; x <= x1; ++x) {
    const double gx = Gap(q, 0, x), gx2 = gx * gx;
    if (gx2 > bound()) continue;
    for (int64_t y = y0; y <= y1; ++y) {
      const double gy = Gap(q, 1, y), gxy2 = gx2 + gy * gy;
      const double b = bound();
      if (gxy2 > b) continue;
      if (std::abs(x - c[0]) == r || std::abs(y - c[1]) == r) {
        // The whole column, less its cells beyond the bound along z.
        auto beyond = [&](int64_t z) {
          const double gz = Gap(q, 2, z);
          return gxy2 + gz * gz > b;
        };
        int64_t za = z0, zb = z1;
        while (za <= zb && beyond(za)) ++za;
        while (zb >= za && beyond(zb)) --zb;
        if (za <= zb) VisitColumn(x, y, za, zb, fn);
        continue;
      }
      // Inside the ring's x-y square (so r > 0) only its two z faces.
      for (const int64_t z : {c[2] - r, c[2] + r}) {
        if (z < z0 || z > z1) continue;
        const double gz = Gap(q, 2, z);
        if (gxy2 + gz * gz <= bound()) VisitCell(x, y, z, fn);
      }
    }
  }
}

template <typename Fn, typename Done, typename Bound>
void GridSearch::GrowRings(const Eigen::Vector3d& q, Fn&& fn, Done&& done, Bound&& bound) const {
  if (xs_.empty()) return;
  int64_t c[3], first = 0, last = 0;
  CellOf(q, c);
  for (int a = 0; a < 3; ++a) {
    first = std::max({first, lo_[a] - c[a], c[a] - hi_[a]});
    last = std::max({last, hi_[a] - c[a], c[a] - lo_[a]});
  }
  for (int64_t r = first; r <= last; ++r) {
    VisitRing(q, c, r, fn, bound);
    // q lies in its own cell: every point beyond ring r is at least r cells away (less a
    // rounding slack for points on a cell's border).
    if (done(double(r) * cell_ * (1.0 - 1e-9))) return;
  }
}

int GridSearch::Nearest(const Eigen::Vector3d& q, double* dist2, double max_dist) const {
  double best = max_dist < 1e150 ? max_dist * max_dist : kInf;
  int arg = -1;
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (q.allFinite() && !(max_dist < 0))
    GrowRings(
        q,
        [&](uint32_t b, uint32_t e) {
          const double* xyz[3] = {xs_.data(), ys_.data(), zs_.data()};
          if (avx2) b = NearestAvx2(xyz, b, e, q, best, arg);
          for (; b < e; ++b) Closer(SquaredDistance(q, P(b)), b, best, arg);
        },
        [&](double reach) { return reach > max_dist || (arg >= 0 && best <= reach * reach); },
        [&] { return best; });
  if (dist2) *dist2 = arg >= 0 ? best : kInf;
  return arg >= 0 ? ids_[size_t(arg)] : -1;
}

void GridSearch::KNearest(const Eigen::Vector3d& q, size_t k, std::vector<Neighbour>& out,
                          double max_dist) const {
  out.clear();
  if (k == 0 || !q.allFinite() || max_dist < 0) return;
  const double bound = max_dist < 1e150 ? max_dist * max_dist : kInf;
  GrowRings(
      q,
      [&](uint32_t b, uint32_t e) {
        for (uint32_t s = b; s < e; ++s) {
          const Neighbour n{ids_[s], SquaredDistance(q, P(s))};
          if (n.dist2 > bound || (out.size() >= k && !(n < out.back()))) continue;
          out.insert(std::upper_bound(out.begin(), out.end(), n), n);
          if (out.size() > k) out.pop_back();
        }
      },
      [&](double reach) {
        return reach > max_dist || (out.size() >= k && out.back().dist2 < reach * reach);
      },
      [&] { return out.size() >= k ? std::min(bound, out.back().dist2) : bound; });
}

void GridSearch::Radius(const Eigen::Vector3d& q, double radius,
                        std::vector<Neighbour>& out) const {
  out.clear();
  if (xs_.empty() || !q.allFinite() || !(radius >= 0)) return;
  if (radius > 1e150) {  // everything (the cell box of q +- radius would overflow)
    for (uint32_t s = 0; s < xs_.size(); ++s) out.push_back({ids_[s], SquaredDistance(q, P(s))});
    std::sort(out.begin(), out.end());
    return;
  }
  const double r2 = radius * radius;
  int64_t lo[3], hi[3];
  CellOf(q - Eigen::Vector3d::Constant(radius), lo);
  CellOf(q + Eigen::Vector3d::Constant(radius), hi);
  for (int a = 0; a < 3; ++a) lo[a] = std::max(lo[a], lo_[a]), hi[a] = std::min(hi[a], hi_[a]);
  if (lo[2] > hi[2]) return;
  for (int64_t x = lo[0]; x <= hi[0]; ++x)
    for (int64_t y = lo[1]; y <= hi[1]; ++y)
      VisitColumn(x, y, lo[2], hi[2], [&](uint32_t b, uint32_t e) {
        for (uint32_t s = b; s < e; ++s) {
          const double d = SquaredDistance(q, P(s));
          if (d <= r2) out.push_back({ids_[s], d});
        }
      });
  std::sort(out.begin(), out.end());
}

}  // namespace evorec::geometry
