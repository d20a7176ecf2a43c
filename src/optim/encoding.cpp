// Rigid encoding: decoding shares evorec_decode_rigid with the kernels; encoding inverts it.
#include "optim/encoding.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "kernels_cl/optim_math.h"

namespace evorec::optim {

Pose DecodeRigid(const Vec& x) {
  double R[9], t[3];
  evorec_decode_rigid(x.data(), R, t);
  Pose pose;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose.R(r, c) = R[3 * r + c];
  }
  pose.t = Eigen::Vector3d(t[0], t[1], t[2]);
  return pose;
}

Vec EncodeRigid(const Pose& pose) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(pose.R).normalized();
  constexpr double kTwoPi = 6.283185307179586;
  auto turn = [&](double y, double x) {  // angle atan2(y, x) as a fraction of a turn in [0, 1)
    return evorec_wrap(std::atan2(y, x) / kTwoPi, 0.0, 1.0);
  };
  Vec x;
  x[0] = std::clamp(q.z() * q.z() + q.w() * q.w(), 0.0, 1.0);
  x[1] = turn(q.x(), q.y());
  x[2] = turn(q.z(), q.w());
  x[3] = pose.t.x();
  x[4] = pose.t.y();
  x[5] = pose.t.z();
  return x;
}

Box RigidBox(double translation_range) {
  if (!(std::isfinite(translation_range) && translation_range > 0)) {
    throw Error(ExitCode::kUsage, "rigid box: translation range must be finite and > 0 m (got " +
                                      std::to_string(translation_range) +
                                      "); hint: the paper uses 0.1");
  }
  Box box;
  box.lower = {0, 0, 0, -translation_range, -translation_range, -translation_range};
  box.upper = {1, 1, 1, translation_range, translation_range, translation_range};
  box.periodic = {false, true, true, false, false, false};
  return box;
}

}  // namespace evorec::optim
