// The multi-start refinement: the closest-point grid, the turned starts, and ICP from many
// starts recovering a pose that a single ICP cannot (a mug-like body fits at any turn about its
// axis; only the small handle tells the turns apart).
#include "recognize/multistart.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "core/metrics.h"
#include "geometry/closest_grid.h"
#include "geometry/neighbours.h"
#include "geometry/principal_axes.h"
#include "mug_like.h"

namespace evorec::recognize {
namespace {

using test::Transformed;

// The multi-start tests' mug: 9 cm tall, a 1.2 x 1.2 x 4 cm handle.
std::vector<Point> SmallHandleMug(int n, uint64_t seed) {
  return test::MugLike(n, seed, {0.09, 0.7, 0.15, 0.012, 0.04});
}

TEST(ClosestPointGrid, MatchesTheExactNearestPointWithinACell) {
  const std::vector<Point> ref = SmallHandleMug(3000, 1);
  const double cell = 0.002;
  const ClosestPointGrid grid(ref, cell, 0.03);
  const geometry::KdTree exact(ref);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  int same = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d q(u(rng), u(rng), u(rng));
    double d2 = 0;
    const int j = exact.Nearest(q, &d2);
    const int k = grid.Nearest(q);
    ASSERT_GE(k, 0);
    same += j == k;
    // The grid answers for the cell centre: at most a cell diagonal farther than the nearest.
    const double dk = (ref[size_t(k)].cast<double>() - q).norm();
    EXPECT_LE(dk, std::sqrt(d2) + std::sqrt(3.0) * cell + 1e-9);
  }
  EXPECT_GT(same, n / 2);
  EXPECT_EQ(ClosestPointGrid({}, cell, 0.01).Nearest(Eigen::Vector3d::Zero()), -1);
}

TEST(RotatedStarts, TurnAboutEachAxisAndKeepThePivot) {
  const Pose pose = Pose::FromAxisAngle({0.3, -0.2, 0.5}, {0.01, 0.02, 0.03});
  const Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d pivot(0.01, -0.02, 0.005);
  const std::vector<Pose> starts = RotatedStarts(pose, axes, pivot, 90.0);
  ASSERT_EQ(starts.size(), 9u);  // 3 axes x {90, 180, 270}
  for (size_t i = 0; i < starts.size(); ++i) {
    const double angle[3] = {90.0, 180.0, 90.0};  // turns of 90, 180 and 270 degrees
    EXPECT_NEAR(RotationErrorDeg(starts[i], pose), angle[i % 3], 1e-6);
    EXPECT_LT((starts[i] * pivot - pose * pivot).norm(), 1e-12);
  }
  EXPECT_EQ(RotatedStarts(pose, axes, pivot, 30.0).size(), 33u);
  EXPECT_TRUE(RotatedStarts(pose, axes, pivot, 0.0).empty());
}

TEST(PrincipalAxes, LargestVarianceFirst) {
  std::vector<Point> pts;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1);
  for (int i = 0; i < 2000; ++i) pts.emplace_back(float(0.01 * g(rng)), float(0.05 * g(rng)), float(0.02 * g(rng)));
  const Eigen::Matrix3d a = geometry::PrincipalAxes(pts);
  EXPECT_GT(std::abs(a(1, 0)), 0.99);  // y first
  EXPECT_GT(std::abs(a(2, 1)), 0.99);  // then z
  EXPECT_GT(std::abs(a(0, 2)), 0.99);  // x last
}

TEST(MultiStartIcp, RecoversAHandleThatOneIcpLeavesTurnedAway) {
  const std::vector<Point> ref = SmallHandleMug(3000, 4);
  const std::vector<Point> scan = SmallHandleMug(2000, 5);  // other samples of the same surface
  const Pose truth = Pose::FromAxisAngle({0.4, 1.1, -0.3}, {0.01, -0.02, 0.015});
  const std::vector<Point> target = Transformed(scan, truth);
  // The body fits, the handle is a quarter turn away about the mug's axis.
  Pose start = truth;
  start.R = truth.R * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const geometry::KdTree index(ref);
  const IcpResult single = RefineIcp(index, ref, target, start);
  EXPECT_GT(RotationErrorDeg(single.pose, truth), 20.0) << "one ICP was expected to stay stuck";

  const ClosestPointGrid grid(ref, 0.002, 0.03);
  std::vector<Pose> starts = {single.pose};
  const std::vector<Pose> turned =
      RotatedStarts(single.pose, geometry::PrincipalAxes(ref), Centroid(ref), 30.0);
  starts.insert(starts.end(), turned.begin(), turned.end());
  const IcpResult multi = MultiStartIcp(index, grid, ref, target, starts);
  EXPECT_LT(RotationErrorDeg(multi.pose, truth), 2.0);
  EXPECT_LT((multi.pose.t - truth.t).norm(), 0.002);
  EXPECT_LT(multi.fitness, 0.5 * single.fitness);
  EXPECT_NEAR(multi.fitness, TargetCentricFitness(index, target, multi.pose), 1e-15);
  // Deterministic, and the exact pairs (no grid) find it too.
  const IcpResult again = MultiStartIcp(index, grid, ref, target, starts);
  EXPECT_TRUE(again.pose.Matrix() == multi.pose.Matrix());
  const IcpResult exact = MultiStartIcp(index, ClosestPointGrid(), ref, target, starts);
  EXPECT_LT(RotationErrorDeg(exact.pose, truth), 2.0);
}

}  // namespace
}  // namespace evorec::recognize
