#include "render/camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace evorec::render {
namespace {

double Quantile(std::vector<double>& v, double q) {
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

}  // namespace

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

Eigen::Vector3d MedianPoint(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> v;
    for (const auto& p : points)
      if (p.allFinite()) v.push_back(p[axis]);
    if (!v.empty()) m[axis] = Quantile(v, 0.5);
  }
  return m;
}

Camera FitCamera(const Eigen::Vector3d& eye, const std::vector<Eigen::Vector3d>& points, int width,
                 int height) {
  Eigen::Vector3d target = MedianPoint(points);
  if ((target - eye).norm() < 1e-9) target = eye + Eigen::Vector3d::UnitZ();
  Camera camera;
  camera.world_to_camera = LookAt(eye, target, DefaultUp((target - eye).normalized()));
  const double distance = (target - eye).norm();
  camera.near = 1e-3 * distance;
  std::vector<double> xs, ys;
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3d c = camera.world_to_camera * p;
    if (c.z() < camera.near) continue;
    xs.push_back(c.x() / c.z());
    ys.push_back(c.y() / c.z());
  }
  if (xs.empty())
    Fail(ExitCode::kDataErr, "nothing to draw: no finite point lies in front of the viewpoint");
  const double x0 = Quantile(xs, 0.005), x1 = Quantile(xs, 0.995);
  const double y0 = Quantile(ys, 0.005), y1 = Quantile(ys, 0.995);
  constexpr double kFill = 0.9;  // of the image the points span
  // A single point (or a line seen end-on) spans nothing: give it a 10-degree field.
  const double span_x = std::max(x1 - x0, 0.17), span_y = std::max(y1 - y0, 0.17 * height / width);
  const double f = kFill * std::min(width / span_x, height / span_y);
  camera.K = {f,
              f,
              0.5 * (width - 1) - f * 0.5 * (x0 + x1),
              0.5 * (height - 1) - f * 0.5 * (y0 + y1),
              width,
              height};
  return camera;
}

}  // namespace evorec::render
