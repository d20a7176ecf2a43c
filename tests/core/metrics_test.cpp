// Metrics on hand-computed cases.
#include <gtest/gtest.h>

#include "core/metrics.h"

namespace evorec {
namespace {

TEST(Metrics, TenDegreesAboutAnyAxisIsTenDegrees) {
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0),
                                     Eigen::Vector3d(1, 2, 3).normalized()}) {
    const Pose truth = Pose::FromAxisAngle(Eigen::Vector3d(0.2, -0.1, 0.4), {1, 2, 3});
    Pose est = truth;
    est.R = Eigen::AngleAxisd(10.0 * M_PI / 180.0, axis).toRotationMatrix() * truth.R;
    EXPECT_NEAR(RotationErrorDeg(est, truth), 10.0, 1e-9);
  }
}

TEST(Metrics, TranslationErrorIsMeasuredAtTheCentroid) {
  // A model whose file origin is 1 m from the object: a 1° rotation about the origin must not
  // become a ~17 mm TE; about the centroid it is the centroid's displacement.
  const Eigen::Vector3d c(1, 0, 0);
  Pose truth;
  Pose est;
  est.R = Eigen::AngleAxisd(M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  est.t = c - est.R * c;  // rotate about the centroid
  EXPECT_NEAR(TranslationError(est, truth, c), 0.0, 1e-12);
  est.t += Eigen::Vector3d(0.003, 0.004, 0);
  EXPECT_NEAR(TranslationError(est, truth, c), 0.005, 1e-12);
}

TEST(Metrics, AddOfAPureTranslationIsItsLength) {
  const std::vector<Point> model = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  Pose est;
  est.t = {0, 0, 0.25};
  EXPECT_NEAR(Add(est, Pose(), model), 0.25, 1e-7);
}

TEST(Metrics, AddSIgnoresASymmetryAddDoesNot) {
  // A square in the xy plane rotated by 90° about z maps onto itself.
  const std::vector<Point> square = {{1, 1, 0}, {-1, 1, 0}, {-1, -1, 0}, {1, -1, 0}};
  Pose est;
  est.R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(AddS(est, Pose(), square), 0.0, 1e-6);
  EXPECT_NEAR(Add(est, Pose(), square), 2.0, 1e-6);
}

}  // namespace
}  // namespace evorec
