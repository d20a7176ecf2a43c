// NearestIndex against brute force on random sizes, plus empty, one-point and far-query cases.
#include <gtest/gtest.h>

#include <random>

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
}

}  // namespace
}  // namespace evorec
