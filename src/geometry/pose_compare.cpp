#include "geometry/pose_compare.h"

#include "core/metrics.h"

namespace evorec::geometry {

bool SamePose(const Pose& a, const Pose& b, const PoseTolerance& tolerance) {
  if (!((a.t - b.t).norm() < tolerance.translation)) return false;
  return RotationErrorDeg(a, b) < tolerance.rotation_deg;
}

}  // namespace evorec::geometry
