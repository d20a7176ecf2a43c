// GridIndex against a brute-force oracle on random clouds, plus empty, one-point and far-outlier
// edge cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>

#include "detect/grid_index.h"
#include "core/random.h"

namespace evorec::detect {
namespace {

std::vector<Point> RandomCloud(size_t n, uint64_t seed, double scale) {
  SplitMix64 rng(seed);
  std::vector<Point> pts(n);
  for (auto& p : pts)
    p = Point(float(rng.Uniform() * scale), float(rng.Uniform() * scale), float(rng.Uniform() * scale));
  return pts;
}

TEST(GridIndex, KnnAndNearestMatchBruteForce) {
  for (size_t n : {1u, 2u, 17u, 500u, 3000u}) {
    const auto pts = RandomCloud(n, n, 1.0);
    GridIndex grid(pts, 0.05);
    SplitMix64 rng(99);
    std::vector<std::pair<double, int>> nn;
    for (int q = 0; q < 50; ++q) {
      const Eigen::Vector3d x(rng.Uniform(), rng.Uniform(), rng.Uniform());
      std::vector<std::pair<double, int>> all;
      for (size_t i = 0; i < n; ++i) all.emplace_back((pts[i].cast<double>() - x).squaredNorm(), int(i));
      std::sort(all.begin(), all.end());
      grid.Knn(x, 5, nn, 1000);
      ASSERT_EQ(nn.size(), std::min<size_t>(5, n));
      for (size_t k = 0; k < nn.size(); ++k) EXPECT_DOUBLE_EQ(nn[k].first, all[k].first);
      double d2 = 0;
      const int i = grid.Nearest(x, 0.05, &d2);
      if (all[0].first <= 0.05 * 0.05) {
        EXPECT_EQ(i, all[0].second);
      } else {
        EXPECT_EQ(i, -1);
      }
      std::vector<int> within;
      grid.Radius(x, 0.12, within);
      const size_t expected = std::count_if(all.begin(), all.end(), [](auto& e) { return e.first <= 0.12 * 0.12; });
      EXPECT_EQ(within.size(), expected);
    }
  }
}

// ForEachWithin's promise, which the four-at-a-time scan must keep to the bit: every point
// within the radius (boundary included) with its exact squared distance, cells x, y, z ascending,
// a cell's points in index order. The oracle sorts a brute force by the documented cell key.
void ExpectCellOrder(const std::vector<Point>& pts, double cell, const Eigen::Vector3d& q,
                     double r) {
  const GridIndex grid(pts, cell);
  Eigen::Vector3d lo = pts[0].cast<double>();
  for (const Point& p : pts) lo = lo.cwiseMin(p.cast<double>());
  const Eigen::Vector3d origin = lo - Eigen::Vector3d::Constant(2.0 * grid.cell());
  std::vector<std::tuple<std::array<int64_t, 3>, int, double>> want;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double d = (pts[i].cast<double>() - q).squaredNorm();
    if (d > r * r) continue;
    std::array<int64_t, 3> c;
    for (int a = 0; a < 3; ++a)
      c[a] = int64_t(std::floor((double(pts[i][a]) - origin[a]) / grid.cell()));
    want.emplace_back(c, int(i), d);
  }
  std::sort(want.begin(), want.end());
  std::vector<std::pair<int, double>> got;
  grid.ForEachWithin(q, r, [&](int i, double d) { got.emplace_back(i, d); });
  ASSERT_EQ(got.size(), want.size());
  for (size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].first, std::get<1>(want[k]));
    EXPECT_EQ(got[k].second, std::get<2>(want[k]));  // bit for bit
  }
}

TEST(GridIndex, ForEachWithinGivesEveryPointInCellOrderWithExactDistances) {
  for (size_t n : {3u, 40u, 3000u}) {
    const auto pts = RandomCloud(n, 7 + n, 0.2);
    SplitMix64 rng(n);
    for (int k = 0; k < 40; ++k) {
      const Eigen::Vector3d q(0.2 * rng.Uniform(), 0.2 * rng.Uniform(), 0.2 * rng.Uniform());
      ExpectCellOrder(pts, 0.01, q, 0.005 + 0.03 * rng.Uniform());
    }
  }
  // A lattice of exactly representable points, queried on a lattice point with a radius of
  // whole steps: many points lie exactly on the sphere and must be kept.
  std::vector<Point> lattice;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j)
      for (int k = 0; k < 5; ++k) lattice.emplace_back(0.25f * i, 0.25f * j, 0.25f * k);
  for (double r : {0.25, 0.5, 0.75}) ExpectCellOrder(lattice, 0.25, {1.0, 1.0, 0.5}, r);
}

TEST(GridIndex, EmptyCloudAndFarOutlierDoNotOverflow) {
  std::vector<Point> none;
  GridIndex empty(none, 0.01);
  EXPECT_EQ(empty.Nearest({0, 0, 0}, 0.01), -1);
  std::vector<Point> pts = RandomCloud(100, 3, 0.1);
  pts.push_back(Point(1e30f, 0, 0));
  GridIndex grid(pts, 0.001);  // 1e33 cells per axis asked: the grid must enlarge its cells
  EXPECT_GE(grid.cell(), 1e30 / double(1 << 21));
  double d2 = 1.0;
  EXPECT_GE(grid.Nearest(pts[5].cast<double>(), grid.cell(), &d2), 0);
  EXPECT_EQ(d2, 0.0);
  std::vector<std::pair<double, int>> nn;
  grid.Knn({1e30, 0, 0}, 1, nn);
  ASSERT_EQ(nn.size(), 1u);
  EXPECT_EQ(nn[0].second, 100);
}

TEST(GridIndex, MedianSpacingOfARegularGrid) {
  std::vector<Point> pts;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) pts.emplace_back(0.005f * i, 0.005f * j, 0.0f);
  EXPECT_NEAR(MedianSpacing(pts), 0.005, 1e-6);
  EXPECT_EQ(MedianSpacing({}), 0.0);
}

}  // namespace
}  // namespace evorec::detect
