// ClosestPointGrid against the propagation it had before its construction was made faster (kept
// here verbatim as the reference): every cell must hold the same point, on fresh random clouds.
#include "geometry/closest_grid.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace evorec::geometry {
namespace {

// The construction before (division per queued cell, bounds checks on every neighbour),
// returning each cell's point and the grid's frame.
struct Reference {
  Eigen::Vector3d origin;
  double cell = 0;
  int dims[3] = {0, 0, 0};
  std::vector<int32_t> index;
};

int Clamp(double v, int n) {
  if (!(v > 0)) return 0;
  return v >= double(n - 1) ? n - 1 : int(v);
}

Reference Build(const std::vector<Point>& points, double cell, double pad) {
  Reference r;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const Point& p : points) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  lo.array() -= pad;
  hi.array() += pad;
  cell = std::max(cell, (hi - lo).maxCoeff() / 256.0);
  r.origin = lo;
  r.cell = cell;
  const double inv_cell = 1.0 / cell;
  int* dims_ = r.dims;
  for (int a = 0; a < 3; ++a) dims_[a] = std::max(1, int(std::ceil((hi[a] - lo[a]) * inv_cell)));
  const size_t n = size_t(dims_[0]) * size_t(dims_[1]) * size_t(dims_[2]);
  std::vector<int32_t>& index_ = r.index;
  index_.assign(n, -1);
  std::vector<float> dist(n, std::numeric_limits<float>::infinity());
  const Eigen::Vector3d origin_ = r.origin;
  auto centre = [&](int x, int y, int z) {
    return Eigen::Vector3d(origin_.x() + (x + 0.5) * cell, origin_.y() + (y + 0.5) * cell,
                           origin_.z() + (z + 0.5) * cell);
  };
  auto at = [&](int x, int y, int z) {
    return (size_t(z) * size_t(dims_[1]) + size_t(y)) * size_t(dims_[0]) + size_t(x);
  };
  std::vector<int32_t> queue;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = points[i].cast<double>();
    const Eigen::Vector3d g = (p - origin_) * inv_cell;
    const int x = Clamp(g.x(), dims_[0]), y = Clamp(g.y(), dims_[1]), z = Clamp(g.z(), dims_[2]);
    const size_t c = at(x, y, z);
    const float d = float((centre(x, y, z) - p).squaredNorm());
    if (d < dist[c]) {
      if (index_[c] < 0) queue.push_back(int32_t(c));
      dist[c] = d;
      index_[c] = int32_t(i);
    }
  }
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
  return r;
}

// A noisy surface (an ellipsoid with a bump) with some scattered points and duplicates.
std::vector<Point> Cloud(std::mt19937& rng, size_t n) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0.02, 0.2);
  const Eigen::Vector3d axes(u(rng), u(rng), u(rng)), c(g(rng), g(rng), g(rng));
  std::vector<Point> pts;
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector3d d(g(rng), g(rng), g(rng));
    d = d.normalized().cwiseProduct(axes) * (i % 20 == 0 ? 1.0 + 0.5 * std::abs(g(rng)) : 1.0);
    pts.push_back((c + d).cast<float>());
    if (i % 50 == 0) pts.push_back(pts.back());
  }
  return pts;
}

TEST(ClosestPointGrid, SameCellsAsThePropagationBeforeOnFreshClouds) {
  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 8; ++trial) {
    // The last trial has more points than 16-bit cells can name.
    const std::vector<Point> pts = Cloud(rng, trial == 7 ? 66000 : 500 + size_t(4000 * u(rng)));
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (const Point& p : pts)
      lo = lo.cwiseMin(p.cast<double>()), hi = hi.cwiseMax(p.cast<double>());
    const double size = (hi - lo).norm();
    // From a few cells per axis to about 150 (the recognizer's: 50 per diameter).
    const double cell = size * (trial == 0 ? 0.3 : 0.007 + 0.05 * u(rng));
    const double pad = size * 0.2 * u(rng);
    const ClosestPointGrid grid(pts, cell, pad);
    const Reference ref = Build(pts, cell, pad);
    ASSERT_EQ(grid.cells(), ref.index.size());
    size_t differ = 0, i = 0;
    for (int z = 0; z < ref.dims[2]; ++z)
      for (int y = 0; y < ref.dims[1]; ++y)
        for (int x = 0; x < ref.dims[0]; ++x, ++i) {
          const Eigen::Vector3d q =
              ref.origin + ref.cell * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
          differ += grid.Nearest(q) != ref.index[i];
        }
    EXPECT_EQ(differ, 0u) << "trial " << trial << ", " << ref.index.size() << " cells";
    // The batch lookup: the same cells as one query at a time, under a random pose.
    std::normal_distribution<double> g(0, 1);
    Pose pose;
    pose.R = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
    pose.t = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 0.05;
    std::vector<int32_t> all;
    grid.NearestAll(pose, pts, all);
    ASSERT_EQ(all.size(), pts.size());
    for (size_t k = 0; k < pts.size(); ++k)
      ASSERT_EQ(all[k], grid.Nearest(pose * pts[k].cast<double>())) << "trial " << trial;
  }
}

}  // namespace
}  // namespace evorec::geometry
