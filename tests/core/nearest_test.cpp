// NearestIndex against brute force on random sizes, plus empty, one-point and far-query cases.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "core/nearest.h"

namespace evorec {
namespace {

TEST(NearestIndex, MatchesBruteForceOnRandomClouds) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.2f, 0.2f);
  for (int n : {1, 2, 17, 500, 5000}) {
    std::vector<Point> pts(n);
    for (auto& p : pts) p = Point(u(rng), u(rng), 0.3f * u(rng));
    const NearestIndex index(pts);
    for (int q = 0; q < 200; ++q) {
      const Eigen::Vector3d x(2 * u(rng), 2 * u(rng), 2 * u(rng));
      double best = 1e300;
      for (const auto& p : pts) best = std::min(best, (p.cast<double>() - x).squaredNorm());
      double d2 = 0;
      const int i = index.Nearest(x, &d2);
      ASSERT_GE(i, 0);
      EXPECT_NEAR(d2, best, 1e-12) << "n=" << n;
    }
  }
}

TEST(NearestIndex, EmptyAndFarOutlier) {
  const NearestIndex empty(std::vector<Point>{});
  EXPECT_EQ(empty.Nearest({0, 0, 0}, nullptr), -1);
  std::vector<Point> pts = {{0, 0, 0}, {0.01f, 0, 0}, {1e30f, 0, 0}};
  const NearestIndex index(pts);
  double d2 = 0;
  EXPECT_EQ(index.Nearest({0.009, 0, 0}, &d2), 1);
  EXPECT_NEAR(d2, 1e-6, 1e-12);
  EXPECT_EQ(index.Nearest({0.5, 0, 0}, &d2, 0.1), -1);
  EXPECT_EQ(index.Nearest({0, 0, 0}, &d2, -1.0), -1);
  EXPECT_EQ(index.Nearest(pts[1].cast<double>(), &d2, 0.0), 1);  // a point exactly at the bound
}

// Brute-force nearest squared distance.
double BruteForce(const std::vector<Point>& pts, const Eigen::Vector3d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : pts) best = std::min(best, (p.cast<double>() - q).squaredNorm());
  return best;
}

// Fresh random surfaces each run (the seed is printed on failure): queries near the surface,
// 1-10 cm off it (inside and around the object), far away, and bounded ones.
TEST(NearestIndex, MatchesBruteForceNearFarAndBounded) {
  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  for (int n : {1, 3, 64, 1000, 4000}) {
    // An ellipsoid-like surface 10-20 cm across, some of it in a tight cluster (duplicates too).
    const Eigen::Vector3d axes(0.05 + 0.05 * u(rng), 0.05 + 0.05 * u(rng), 0.05 + 0.05 * u(rng));
    std::vector<Point> pts(n);
    for (auto& p : pts) {
      const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      p = axes.cwiseProduct(d).cast<float>();
    }
    if (n > 10) pts[1] = pts[0];
    const NearestIndex index(pts);
    const double bound = 0.025 * 2 * axes.maxCoeff();
    for (int k = 0; k < 300; ++k) {
      const Eigen::Vector3d on = pts[size_t(u(rng) * n) % n].cast<double>();
      const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      const int kind = k % 4;
      const Eigen::Vector3d q = kind == 0   ? on + 0.001 * dir * u(rng)         // near
                                : kind == 1 ? on + (0.01 + 0.09 * u(rng)) * dir  // 1-10 cm off
                                : kind == 2 ? on + 2.0 * dir                     // far away
                                            : on;                                // on a point
      const double best = BruteForce(pts, q);
      double d2 = -1;
      const int i = index.Nearest(q, &d2);
      ASSERT_GE(i, 0);
      ASSERT_LT(i, n);
      EXPECT_NEAR(d2, best, 1e-12 * best) << "n=" << n << " kind=" << kind;
      EXPECT_NEAR(d2, (pts[i].cast<double>() - q).squaredNorm(), 1e-12 * best);
      // Bounded: found exactly when the nearest point lies within the bound, then the same one.
      double b2 = -1;
      const int j = index.Nearest(q, &b2, bound);
      if (best <= bound * bound) {
        ASSERT_GE(j, 0) << "n=" << n << " kind=" << kind;
        EXPECT_NEAR(b2, best, 1e-12 * best);
      } else {
        EXPECT_EQ(j, -1) << "n=" << n << " kind=" << kind;
        EXPECT_TRUE(std::isinf(b2));
      }
    }
  }
}

TEST(NearestIndex, SkipsNonFinitePointsAndMoves) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Point> pts = {{nan, 0, 0}, {1, 0, 0}, {0, std::numeric_limits<float>::infinity(), 0},
                            {2, 0, 0}};
  NearestIndex index(pts);
  double d2 = 0;
  EXPECT_EQ(index.Nearest({1.9, 0, 0}, &d2), 3);  // indices of the caller's vector
  EXPECT_NEAR(d2, 0.01, 1e-12);
  const NearestIndex moved(std::move(index));
  EXPECT_EQ(moved.Nearest({0.9, 0, 0}, &d2), 1);
  EXPECT_EQ(NearestIndex(std::vector<Point>(3, {nan, nan, nan})).Nearest({0, 0, 0}, &d2), -1);
  EXPECT_TRUE(std::isinf(d2));
}

}  // namespace
}  // namespace evorec
