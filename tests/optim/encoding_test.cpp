// Rigid encoding: the box, the Shoemake map's round trip, and that uniform x gives uniform
// (Haar) rotations while a naive Euler box does not.
#include "optim/encoding.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"

namespace evorec::optim {
namespace {

Eigen::Quaterniond RandomQuaternion(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

TEST(Encoding, RigidBoxHasFullRotationsAndTheTranslationRange) {
  const Box box = RigidBox(0.1);
  for (int d = 0; d < 3; ++d) {
    EXPECT_EQ(box.lower[d], 0.0);
    EXPECT_EQ(box.upper[d], 1.0);
    EXPECT_EQ(box.lower[d + 3], -0.1);
    EXPECT_EQ(box.upper[d + 3], 0.1);
    EXPECT_FALSE(box.periodic[d + 3]);
  }
  EXPECT_FALSE(box.periodic[0]);
  EXPECT_TRUE(box.periodic[1]);
  EXPECT_TRUE(box.periodic[2]);
  for (double bad : {0.0, -0.1, std::nan("")}) {
    try {
      RigidBox(bad);
      FAIL() << "no error for " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kUsage);
    }
  }
}

TEST(Encoding, RoundTripOnRandomRotations) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> t(-0.1, 0.1);
  const Box box = RigidBox(0.1);
  for (int k = 0; k < 2000; ++k) {
    const Pose pose = Pose::FromQuaternion(RandomQuaternion(rng), {t(rng), t(rng), t(rng)});
    const Vec x = EncodeRigid(pose);
    for (int d = 0; d < kDim; ++d) {
      EXPECT_GE(x[d], box.lower[d]);
      EXPECT_TRUE(box.periodic[d] ? x[d] < box.upper[d] : x[d] <= box.upper[d]);
    }
    const Pose back = DecodeRigid(x);
    EXPECT_LT((back.R - pose.R).cwiseAbs().maxCoeff(), 1e-12) << "case " << k;
    EXPECT_LT((back.t - pose.t).norm(), 1e-15);
  }
  // The poles of the map (u1 = 0 or 1) and the identity round-trip too.
  for (const Eigen::Quaterniond& q :
       {Eigen::Quaterniond::Identity(), Eigen::Quaterniond(0, 1, 0, 0),
        Eigen::Quaterniond(0, 0, 0, 1)}) {
    const Pose pose = Pose::FromQuaternion(q, Eigen::Vector3d::Zero());
    EXPECT_LT((DecodeRigid(EncodeRigid(pose)).R - pose.R).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Encoding, DecodedRotationsAreProperAndPeriodicDimsWrap) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 1000; ++k) {
    Vec x = {u(rng), u(rng), u(rng), 0.01, -0.02, 0.03};
    const Pose p = DecodeRigid(x);
    EXPECT_LT((p.R * p.R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(p.R.determinant(), 1.0, 1e-12);
    Vec shifted = x;
    shifted[1] += 1.0;
    shifted[2] -= 1.0;
    EXPECT_LT((DecodeRigid(shifted).R - p.R).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(p.t, Eigen::Vector3d(0.01, -0.02, 0.03));
  }
}

// Haar moments: E[R] = 0 and E[trace(R)^2] = 1 (the rotation representation is irreducible).
struct Moments {
  double max_abs_mean_entry;
  double mean_trace_sq;
};
template <class Sample>
Moments Measure(Sample sample, int n) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  double trace_sq = 0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix3d R = sample();
    sum += R;
    trace_sq += R.trace() * R.trace();
  }
  return {(sum / n).cwiseAbs().maxCoeff(), trace_sq / n};
}

TEST(Encoding, UniformBoxSamplesAreHaarUniform) {
  const int n = 40000;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  const Moments m = Measure([&] { return DecodeRigid({u(rng), u(rng), u(rng), 0, 0, 0}).R; }, n);
  // Each entry has variance 1/3, so the mean's sd is 0.0029: 0.015 is 5 sd. trace^2 has sd
  // ~1.4 per sample, 0.007 for the mean: 0.04 is ~5.5 sd.
  EXPECT_LT(m.max_abs_mean_entry, 0.015);
  EXPECT_NEAR(m.mean_trace_sq, 1.0, 0.04);
  // The same test rejects a naive Euler box (yaw, pitch, roll uniform), so it has power.
  const Moments euler = Measure(
      [&] {
        return Pose::FromEulerZYX(M_PI * (2 * u(rng) - 1), M_PI * (2 * u(rng) - 1),
                                  M_PI * (2 * u(rng) - 1), Eigen::Vector3d::Zero())
            .R;
      },
      n);
  EXPECT_GT(std::abs(euler.mean_trace_sq - 1.0), 0.08);  // analytically 0.875
}

}  // namespace
}  // namespace evorec::optim
