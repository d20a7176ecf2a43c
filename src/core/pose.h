// A rigid transform p_scene = R p_model + t, in double precision, with the conversions users ask for.
#pragma once
#include <Eigen/Geometry>

namespace evorec {

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  static Pose Identity() { return {}; }
  static Pose FromMatrix(const Eigen::Matrix4d& T);
  /// Axis-angle as a rotation vector (axis * angle, radians).
  static Pose FromAxisAngle(const Eigen::Vector3d& rotvec, const Eigen::Vector3d& t);
  /// Euler ZYX: R = Rz(yaw) * Ry(pitch) * Rx(roll), radians.
  static Pose FromEulerZYX(double yaw, double pitch, double roll, const Eigen::Vector3d& t);
  static Pose FromQuaternion(const Eigen::Quaterniond& q, const Eigen::Vector3d& t);

  Eigen::Matrix4d Matrix() const;
  Eigen::Vector3d AxisAngle() const;
  Eigen::Vector3d EulerZYX() const;  ///< (yaw, pitch, roll)
  Eigen::Quaterniond Quaternion() const;

  Pose Inverse() const;
  Pose operator*(const Pose& other) const;  ///< this ∘ other
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return R * p + t; }
};

}  // namespace evorec
