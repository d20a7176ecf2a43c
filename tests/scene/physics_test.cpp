// Bullet settling on simple bodies: a tumbling box lands on a face, a box dropped on another
// rests on top of it, the hulls are exact where they should be.
#include "scene/physics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "scene/random.h"

namespace evorec::scene {
namespace {

ConvexHull BoxHull(const Eigen::Vector3d& e) {
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i)
    corners.push_back(
        Eigen::Vector3d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1).cwiseProduct(e / 2));
  return SupportHull(corners);
}

double Lowest(const Body& b, const Pose& p) {
  double z = 1e9;
  for (const auto& v : b.hull.vertices) z = std::min(z, (p * v).z());
  return z;
}

TEST(Physics, HullsAreExactForBoxesAndHoldTheirPoints) {
  const ConvexHull box = BoxHull({0.1, 0.06, 0.04});
  EXPECT_EQ(box.vertices.size(), 8u);
  EXPECT_NEAR(box.volume, 0.1 * 0.06 * 0.04, 1e-9);  // Bullet computes in float
  EXPECT_LT(box.centroid.norm(), 1e-7);
  Rng rng(3);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 500; ++i)
    pts.push_back(Eigen::Vector3d(rng.Gaussian(), rng.Gaussian(), rng.Gaussian()) * 0.05);
  const ConvexHull h = ComputeHull(pts);
  ASSERT_FALSE(h.faces.empty());
  EXPECT_GT(h.volume, 0.0);
  // Bullet merges nearly coplanar faces: points may stick out of the fanned faces by < 0.1 mm.
  for (const auto& p : pts) EXPECT_LE(HullDistance(h, p), 1e-4);
  EXPECT_LT(HullDistance(h, h.centroid), 0.0);
}

TEST(Physics, ATumblingBoxLandsOnAFace) {
  Body b;
  b.hull = BoxHull({0.1, 0.06, 0.04});
  Rng rng(8);
  b.pose.R = rng.Rotation();
  b.pose.t = Eigen::Vector3d(0, 0, 0.2);
  const SettleResult r = Settle({b}, SettleOptions{});
  ASSERT_TRUE(r.at_rest);
  const Pose& p = r.poses[0];
  EXPECT_NEAR(Lowest(b, p), 0.0, 0.0015);
  // One box axis points along z (within 2 degrees).
  const double best = p.R.row(2).cwiseAbs().maxCoeff();
  EXPECT_GT(best, std::cos(2.0 * M_PI / 180));
}

TEST(Physics, ABoxDroppedOnAnotherRestsOnTopAndTheyStayApart) {
  Body base, top;
  base.hull = BoxHull({0.2, 0.2, 0.05});
  base.pose.t = Eigen::Vector3d(0, 0, 0.03);
  top.hull = BoxHull({0.06, 0.06, 0.04});
  top.pose.t = Eigen::Vector3d(0.01, -0.02, 0.2);
  const SettleResult r = Settle({base, top}, SettleOptions{});
  ASSERT_TRUE(r.at_rest);
  EXPECT_NEAR(r.poses[0].t.z(), 0.025, 0.0015);
  EXPECT_NEAR(r.poses[1].t.z(), 0.05 + 0.02, 0.002);
  EXPECT_LT(r.max_penetration, 0.002);
  // Same bodies, same steps, same poses.
  const SettleResult again = Settle({base, top}, SettleOptions{});
  EXPECT_EQ(again.steps, r.steps);
  EXPECT_EQ(again.poses[1].t, r.poses[1].t);
}

}  // namespace
}  // namespace evorec::scene
