// Grid k-NN and PCA normals (see normals.h). Duplicates are folded before the search so that
// piles of identical points neither slow the grid down nor produce zero covariances.
#include "io/normals.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <queue>

namespace evorec::io {
namespace {
constexpr int64_t kAxisCells = int64_t(1) << 20;  // 21 bits per axis in a key

// Per-axis value at quantile q (0..1) of finite points.
double Quantile(const std::vector<Point>& pts, int axis, double q) {
  std::vector<float> v(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) v[i] = pts[i][axis];
  // Rounded outwards, so small clouds use their true minimum and maximum.
  const double pos = q * double(v.size() - 1);
  const size_t k = std::min(v.size() - 1, size_t(q < 0.5 ? std::floor(pos) : std::ceil(pos)));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}
}  // namespace

uint64_t NeighbourGrid::KeyOf(const Eigen::Vector3d& p, int64_t* ijk) const {
  uint64_t key = 0;
  for (int a = 0; a < 3; ++a) {
    const double c = std::floor((p[a] - origin_[a]) / cell_);
    const int64_t i = c < 0 ? 0 : c >= double(kAxisCells - 1) ? kAxisCells - 1 : int64_t(c);
    if (ijk) ijk[a] = i;
    key |= uint64_t(i) << (21 * a);
  }
  return key;
}

NeighbourGrid::NeighbourGrid(const std::vector<Point>& points, double per_cell) : points_(points) {
  const size_t n = points.size();
  if (n == 0) return;
  // Robust extent (2nd..98th percentile) so one outlier at 1e30 does not make one giant cell.
  Eigen::Vector3d lo, hi;
  for (int a = 0; a < 3; ++a) lo[a] = Quantile(points, a, 0.02), hi[a] = Quantile(points, a, 0.98);
  Eigen::Vector3d ext = (hi - lo).cwiseMax(1e-12);
  const double largest = ext.maxCoeff();
  ext = ext.cwiseMax(largest * 1e-3);  // flat or linear clouds
  origin_ = lo - ext * 0.5;
  cell_ = std::cbrt(ext.prod() / double(n) * per_cell);
  // The volume guess overestimates cell counts for surfaces: correct it from the occupancy
  // (points per occupied cell grow like h^2 on a surface).
  std::vector<uint64_t> keys(n);
  for (int iter = 0; iter < 3; ++iter) {
    cell_ = std::max(cell_, largest * 2.0 / double(kAxisCells));
    for (size_t i = 0; i < n; ++i) keys[i] = KeyOf(points[i].cast<double>(), nullptr);
    std::sort(keys.begin(), keys.end());
    const double occupied = double(std::unique(keys.begin(), keys.end()) - keys.begin());
    const double avg = double(n) / occupied;
    if (std::abs(avg - per_cell) < 0.3 * per_cell) break;
    cell_ *= std::clamp(std::sqrt(per_cell / avg), 0.25, 4.0);
  }
  cell_ = std::max(cell_, largest * 2.0 / double(kAxisCells));
  std::vector<std::pair<uint64_t, uint32_t>> by_key(n);
  for (size_t i = 0; i < n; ++i) by_key[i] = {KeyOf(points[i].cast<double>(), nullptr), uint32_t(i)};
  std::sort(by_key.begin(), by_key.end());
  order_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    order_[i] = by_key[i].second;
    if (i == 0 || by_key[i].first != by_key[i - 1].first) cells_.push_back({by_key[i].first, uint32_t(i)});
  }
}

void NeighbourGrid::KNearest(const Point& q, size_t k, std::vector<uint32_t>* out,
                             int max_rings) const {
  out->clear();
  if (points_.empty() || k == 0) return;
  int64_t c[3];
  KeyOf(q.cast<double>(), c);
  std::priority_queue<std::pair<float, uint32_t>> best;  // max-heap of the k nearest so far
  auto visit = [&](int64_t x, int64_t y, int64_t z) {
    if (x < 0 || y < 0 || z < 0 || x >= kAxisCells || y >= kAxisCells || z >= kAxisCells) return;
    const uint64_t key = uint64_t(x) | uint64_t(y) << 21 | uint64_t(z) << 42;
    auto it = std::lower_bound(cells_.begin(), cells_.end(), std::make_pair(key, uint32_t(0)));
    if (it == cells_.end() || it->first != key) return;
    const size_t end = it + 1 == cells_.end() ? order_.size() : (it + 1)->second;
    for (size_t j = it->second; j < end; ++j) {
      const float d = (points_[order_[j]] - q).squaredNorm();
      if (best.size() < k) {
        best.push({d, order_[j]});
      } else if (d < best.top().first) {
        best.pop();
        best.push({d, order_[j]});
      }
    }
  };
  for (int r = 0; r <= max_rings; ++r) {
    for (int64_t dx = -r; dx <= r; ++dx)
      for (int64_t dy = -r; dy <= r; ++dy)
        for (int64_t dz = -r; dz <= r; ++dz)
          if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) == r) visit(c[0] + dx, c[1] + dy, c[2] + dz);
    // Cells beyond ring r are at least r cells away from q.
    const double reach = double(r) * cell_;
    if (best.size() == k && double(best.top().first) <= reach * reach) break;
  }
  out->resize(best.size());
  for (size_t i = best.size(); i-- > 0;) (*out)[i] = best.top().second, best.pop();
}

NormalStats EstimateNormals(Cloud& cloud, const Eigen::Vector3d& away_from, size_t k) {
  NormalStats stats;
  const size_t n = cloud.size();
  cloud.normals.assign(n, Point(0, 0, 1));
  // Fold exact duplicates: unique[u] is a representative, of[i] the unique index of point i.
  // Non-finite points keep +z and take no part (callers normally drop them first).
  std::vector<uint32_t> idx;
  idx.reserve(n);
  for (size_t i = 0; i < n; ++i)
    if (cloud.points[i].allFinite()) idx.push_back(uint32_t(i));
  auto less = [&](uint32_t a, uint32_t b) {
    const Point &p = cloud.points[a], &q = cloud.points[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  };
  std::sort(idx.begin(), idx.end(), less);
  std::vector<Point> unique;
  std::vector<uint32_t> of(n);
  for (size_t i = 0; i < idx.size(); ++i) {
    if (i > 0 && cloud.points[idx[i]] == cloud.points[idx[i - 1]]) {
      ++stats.duplicates;
    } else {
      unique.push_back(cloud.points[idx[i]]);
    }
    of[idx[i]] = uint32_t(unique.size() - 1);
  }
  const NeighbourGrid grid(unique, std::max(4.0, double(k) / 2.0));
  std::vector<Point> normal_of(unique.size());
  std::vector<uint32_t> nn;
  for (size_t u = 0; u < unique.size(); ++u) {
    const Eigen::Vector3d p = unique[u].cast<double>();
    Eigen::Vector3d away = p - away_from;
    Eigen::Vector3d normal = away.norm() > 0 ? Eigen::Vector3d(away.normalized()) : Eigen::Vector3d::UnitZ();
    grid.KNearest(unique[u], k, &nn);
    bool ok = false;
    if (nn.size() >= 3) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (uint32_t j : nn) mean += unique[j].cast<double>();
      mean /= double(nn.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (uint32_t j : nn) {
        const Eigen::Vector3d d = unique[j].cast<double>() - mean;
        cov += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
      // A neighbourhood on a line (middle eigenvalue ~0) has no defined normal.
      if (eig.info() == Eigen::Success && ev[1] > 1e-12 * ev[2] && ev[2] > 0) {
        normal = eig.eigenvectors().col(0).normalized();
        ok = normal.allFinite();
      }
    }
    if (!ok) {
      ++stats.degenerate;
      normal = away.norm() > 0 ? Eigen::Vector3d(away.normalized()) : Eigen::Vector3d::UnitZ();
    }
    if (normal.dot(away) < 0) normal = -normal;
    normal_of[u] = normal.cast<float>();
  }
  for (uint32_t i : idx) cloud.normals[i] = normal_of[of[i]];
  return stats;
}

}  // namespace evorec::io
