#include "core/pose.h"

#include <algorithm>
#include <cmath>

namespace evorec {

Pose Pose::FromMatrix(const Eigen::Matrix4d& T) {
  Pose p;
  p.R = T.topLeftCorner<3, 3>();
  p.t = T.topRightCorner<3, 1>();
  return p;
}

Pose Pose::FromAxisAngle(const Eigen::Vector3d& rotvec, const Eigen::Vector3d& t) {
  Pose p;
  const double angle = rotvec.norm();
  if (angle > 0.0) p.R = Eigen::AngleAxisd(angle, rotvec / angle).toRotationMatrix();
  p.t = t;
  return p;
}

Pose Pose::FromEulerZYX(double yaw, double pitch, double roll, const Eigen::Vector3d& t) {
  Pose p;
  p.R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
  p.t = t;
  return p;
}

Pose Pose::FromQuaternion(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  Pose p;
  p.R = q.normalized().toRotationMatrix();
  p.t = t;
  return p;
}

Eigen::Matrix4d Pose::Matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = t;
  return T;
}

Eigen::Vector3d Pose::AxisAngle() const {
  Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

Eigen::Vector3d Pose::EulerZYX() const {
  // Closed form rather than Eigen's eulerAngles, whose ranges differ from the usual yaw/pitch/roll.
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  double yaw, roll;
  if (std::abs(R(2, 0)) < 1.0 - 1e-12) {
    yaw = std::atan2(R(1, 0), R(0, 0));
    roll = std::atan2(R(2, 1), R(2, 2));
  } else {  // gimbal lock: put all of the remaining rotation into yaw
    roll = 0.0;
    yaw = std::atan2(-R(0, 1), R(1, 1));
  }
  return {yaw, pitch, roll};
}

Eigen::Quaterniond Pose::Quaternion() const { return Eigen::Quaterniond(R).normalized(); }

Pose Pose::Inverse() const {
  Pose p;
  p.R = R.transpose();
  p.t = -(p.R * t);
  return p;
}

Pose Pose::operator*(const Pose& o) const {
  Pose p;
  p.R = R * o.R;
  p.t = R * o.t + t;
  return p;
}

}  // namespace evorec
