// Cloud summaries: centroid in double precision, diameter, non-finite dropping.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/cloud.h"

namespace evorec {
namespace {

TEST(Cloud, CentroidAndBounds) {
  const std::vector<Point> pts = {{0, 0, 0}, {2, 0, 0}, {0, 4, 0}, {2, 4, 6}};
  EXPECT_TRUE(Centroid(pts).isApprox(Eigen::Vector3d(1, 2, 1.5)));
  const Bounds b = ComputeBounds(pts);
  EXPECT_TRUE(b.max.isApprox(Eigen::Vector3d(2, 4, 6)));
  EXPECT_TRUE(b.min.isZero());
}

TEST(Cloud, DiameterOfASphereSampleIsTwiceTheRadius) {
  std::mt19937 rng(1);
  std::normal_distribution<float> n;
  std::vector<Point> pts;
  for (int i = 0; i < 20000; ++i) pts.push_back(Point(n(rng), n(rng), n(rng)).normalized() * 0.5f);
  EXPECT_NEAR(Diameter(pts), 1.0, 2e-3);
  pts.resize(100);
  EXPECT_LE(Diameter(pts), 1.0 + 1e-6);
}

TEST(Cloud, DropNonFiniteCountsNanAndInf) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  Cloud c;
  c.points = {{0, 0, 0}, {nan, 0, 0}, {1, inf, 0}, {1, 1, 1}};
  const DropCounts d = DropNonFinite(c);
  EXPECT_EQ(d.nan, 1u);
  EXPECT_EQ(d.inf, 1u);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_TRUE(c.points[1].isApprox(Point(1, 1, 1)));
}

}  // namespace
}  // namespace evorec
