// Pose conversions round-trip on random poses to 1e-6.
#include <gtest/gtest.h>

#include <random>

#include "core/pose.h"

namespace evorec {
namespace {

Pose RandomPose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return Pose::FromQuaternion(q, Eigen::Vector3d(n(rng), n(rng), n(rng)));
}

void ExpectNear(const Pose& a, const Pose& b, double tol = 1e-6) {
  EXPECT_LT((a.R - b.R).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((a.t - b.t).cwiseAbs().maxCoeff(), tol);
}

TEST(Pose, ConversionsRoundTripOnRandomPoses) {
  std::mt19937 rng(7);
  for (int i = 0; i < 200; ++i) {
    const Pose p = RandomPose(rng);
    ExpectNear(Pose::FromMatrix(p.Matrix()), p);
    ExpectNear(Pose::FromAxisAngle(p.AxisAngle(), p.t), p);
    const Eigen::Vector3d e = p.EulerZYX();
    ExpectNear(Pose::FromEulerZYX(e[0], e[1], e[2], p.t), p);
    ExpectNear(Pose::FromQuaternion(p.Quaternion(), p.t), p);
    ExpectNear(p * p.Inverse(), Pose::Identity());
  }
}

TEST(Pose, EulerGimbalLockStillRoundTrips) {
  const Pose p = Pose::FromEulerZYX(0.3, M_PI / 2, 0.2, Eigen::Vector3d::Zero());
  const Eigen::Vector3d e = p.EulerZYX();
  ExpectNear(Pose::FromEulerZYX(e[0], e[1], e[2], p.t), p);
}

TEST(Pose, ComposesAsMatrices) {
  std::mt19937 rng(3);
  const Pose a = RandomPose(rng), b = RandomPose(rng);
  EXPECT_LT(((a * b).Matrix() - a.Matrix() * b.Matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace evorec
