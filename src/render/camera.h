// Cameras for the rasterizer: BOP/OpenCV pinhole intrinsics or an orthographic projection, and
// a world -> camera pose (camera frame: x right, y down, z forward, as OpenCV and BOP).
#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/pose.h"

namespace evorec::render {

/// Pinhole intrinsics in pixels (BOP's cam_K: u = fx x / z + cx, v = fy y / z + cy). Pixel
/// (col, row) is sampled at its centre, which sits at (u, v) = (col, row) (OpenCV convention).
struct Intrinsics {
  double fx = 500, fy = 500;  ///< focal lengths (px); orthographic: pixels per metre
  double cx = 319.5, cy = 239.5;
  int width = 640, height = 480;
};

enum class Projection {
  kPinhole,       ///< u = fx x / z + cx
  kOrthographic,  ///< u = fx x + cx (fx in pixels per metre); depth is still z
};

struct Camera {
  Intrinsics K;
  Projection projection = Projection::kPinhole;
  Pose world_to_camera;  ///< p_camera = R p_world + t
  double near = 1e-4;    ///< surfaces closer than this (m, along z) are clipped
};

/// (u, v, z) of a camera-frame point; z is the depth along the optical axis. Only meaningful
/// for z >= near (pinhole).
inline Eigen::Vector3d ProjectCamera(const Camera& c, const Eigen::Vector3d& p) {
  if (c.projection == Projection::kOrthographic)
    return {c.K.fx * p.x() + c.K.cx, c.K.fy * p.y() + c.K.cy, p.z()};
  return {c.K.fx * p.x() / p.z() + c.K.cx, c.K.fy * p.y() / p.z() + c.K.cy, p.z()};
}

/// The world -> camera pose of a camera at `eye` looking at `target`, with `up` (world) pointing
/// up in the image (it may not be parallel to the view direction).
Pose LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up);

/// An up direction for a view along `forward` (unit): world +z unless the view is within ~25
/// degrees of vertical (a scanner's own frame, which looks along z), then world -y, the
/// image-up of a camera frame.
Eigen::Vector3d DefaultUp(const Eigen::Vector3d& forward);

/// A pinhole camera of width x height at `eye` looking at the per-axis median of `points`
/// (world frame), up by DefaultUp, its focal length and principal point chosen so that all but
/// the outermost 0.5 % of the points in front of it (each side) fill the image within a margin.
/// Non-finite points are ignored; Error kDataErr when no point is finite or none lies in front.
Camera FitCamera(const Eigen::Vector3d& eye, const std::vector<Eigen::Vector3d>& points, int width,
                 int height);

/// The per-axis median of the finite points (zero when there are none).
Eigen::Vector3d MedianPoint(const std::vector<Eigen::Vector3d>& points);

}  // namespace evorec::render
