#include "render/camera.h"

#include <Eigen/Geometry>
#include <cmath>

namespace evorec::render {

Pose LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  // Image y points down, so the camera's y axis is the world's "down" made orthogonal to z.
  const Eigen::Vector3d x = z.cross(up).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Pose camera_to_world;
  camera_to_world.R.col(0) = x;
  camera_to_world.R.col(1) = y;
  camera_to_world.R.col(2) = z;
  camera_to_world.t = eye;
  return camera_to_world.Inverse();
}

Eigen::Vector3d DefaultUp(const Eigen::Vector3d& forward) {
  if (std::abs(forward.z()) < std::cos(25.0 * M_PI / 180.0)) return Eigen::Vector3d::UnitZ();
  return -Eigen::Vector3d::UnitY();
}

}  // namespace evorec::render
