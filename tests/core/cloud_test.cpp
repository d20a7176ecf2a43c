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

// --- the double-precision origin (bad-inputs.md case 18) ---
TEST(CloudOrigin, NoOriginNearZeroAndTheRoundedMedianFarAway) {
  EXPECT_TRUE(ChooseOrigin({{1, 2, 3}, {9999, -9999, 0}, {5, 5, 5}}).isZero());
  const Eigen::Vector3d o = ChooseOrigin({{1e6 + 0.4, 2, 3}, {1e6 + 0.6, 2, 3}, {1e6 + 0.7, 2, 3}});
  EXPECT_EQ(o, Eigen::Vector3d(1e6 + 1, 2, 3));
  EXPECT_TRUE(ChooseOrigin({}).isZero());
}

TEST(CloudOrigin, OneFarOutlierOrNonFinitePointDoesNotMoveTheOrigin) {
  std::vector<Eigen::Vector3d> p(50, Eigen::Vector3d(0.1, 0.2, 0.3));
  p.push_back(Eigen::Vector3d::Constant(1e30));
  p.push_back(Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_TRUE(ChooseOrigin(p).isZero());
  for (auto& q : p) q += Eigen::Vector3d(1e6, 0, 0);
  EXPECT_EQ(ChooseOrigin(p), Eigen::Vector3d(1e6, 0, 0));
}

TEST(CloudOrigin, FromAbsoluteKeepsMicrometresAt1e6Metres) {
  const std::vector<Eigen::Vector3d> p = {{1e6 + 0.123456, -1e6, 5}, {1e6, -1e6 - 0.000321, 5.5}};
  const Cloud c = FromAbsolute(p);
  EXPECT_FALSE(c.origin.isZero());
  for (size_t i = 0; i < p.size(); ++i) EXPECT_LT((Absolute(c, i) - p[i]).norm(), 1e-7);
  EXPECT_LT((Centroid(c) - 0.5 * (p[0] + p[1])).norm(), 1e-7);
  const Bounds b = ComputeBounds(c);
  EXPECT_NEAR(b.max.x(), 1e6 + 0.123456, 1e-7);
  EXPECT_NEAR(b.min.y(), -1e6 - 0.000321, 1e-7);
}

TEST(CloudOrigin, TranslatedCentresAFarCloudExactlyAndDropsTheOrigin) {
  const std::vector<Eigen::Vector3d> p = {{1e6 + 0.1, 7, -1e6}, {1e6 - 0.1, 7.2, -1e6 + 0.05}};
  Cloud c = FromAbsolute(p);
  c.sensor_origin = Eigen::Vector3d(1e6, 8, -1e6);
  const Eigen::Vector3d centre = Centroid(c);
  const Cloud t = Translated(c, centre);
  EXPECT_TRUE(t.origin.isZero());
  for (size_t i = 0; i < p.size(); ++i)
    EXPECT_LT((t.points[i].cast<double>() - (p[i] - centre)).norm(), 1e-7);
  EXPECT_LT((*t.sensor_origin - (Eigen::Vector3d(1e6, 8, -1e6) - centre)).norm(), 1e-9);
}

TEST(CloudOrigin, TranslatedOfACloudWithoutOriginIsUnchanged) {
  Cloud c;
  c.points = {{0.1f, 0.2f, 0.3f}, {1.5f, -2.25f, 3.f}};
  const Eigen::Vector3d off(0.3, -0.7, 1.1);
  const Cloud t = Translated(c, off);
  for (size_t i = 0; i < c.size(); ++i)
    EXPECT_EQ(t.points[i], (c.points[i].cast<double>() - off).cast<float>());
}

TEST(CloudOrigin, RebasedAndWithAutoOriginMoveNoPoint) {
  Cloud c;
  for (int i = 0; i < 20; ++i) c.points.emplace_back(0.01f * float(i), 1.f, 2.f);
  c.origin = Eigen::Vector3d(5e5, 0, -5e5);
  const Cloud r = Rebased(c, Eigen::Vector3d(5e5 + 1, 0, -5e5));
  EXPECT_EQ(r.origin, Eigen::Vector3d(5e5 + 1, 0, -5e5));
  for (size_t i = 0; i < c.size(); ++i) EXPECT_LT((Absolute(r, i) - Absolute(c, i)).norm(), 1e-7);
  const Cloud a = WithAutoOrigin(Rebased(c, Eigen::Vector3d::Zero()));  // float at 5e5: 1/32 m steps
  EXPECT_FALSE(a.origin.isZero());
  Mesh m{c.points, {{0, 1, 2}}, c.origin};
  const Mesh mr = Rebased(m, Eigen::Vector3d::Zero());
  EXPECT_TRUE(mr.origin.isZero());
  EXPECT_NEAR(mr.vertices[0].x(), 5e5, 0.04);
}

}  // namespace
}  // namespace evorec
