// Perspective binning around the mean viewing direction; the pixel size follows the scene's own
// sampling so that a surface facing the sensor fills most pixels.
#include "detect/range_image.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "detect/grid_index.h"

namespace evorec::detect {
namespace {
constexpr double kMinCos = 0.05;          // rays beyond ~87 degrees off-axis are not imaged
constexpr size_t kMaxPixels = 16u << 20;  // the pixel grows rather than exceed this
}  // namespace

RangeImage::RangeImage(const std::vector<Point>& points, const Eigen::Vector3d& origin,
                       double pixel_factor, double spacing)
    : origin_(origin) {
  if (points.size() < 3) return;
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  std::vector<double> ranges;
  for (const Point& p : points) {
    const Eigen::Vector3d d = p.cast<double>() - origin;
    const double r = d.norm();
    if (r > 0) axis += d / r, ranges.push_back(r);
  }
  if (axis.norm() < 1e-9 || ranges.empty()) return;
  axis.normalize();
  const Eigen::Vector3d helper =
      std::abs(axis.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d x = helper.cross(axis).normalized();
  const Eigen::Vector3d y = axis.cross(x);
  axes_.row(0) = x;
  axes_.row(1) = y;
  axes_.row(2) = axis;
  std::nth_element(ranges.begin(), ranges.begin() + ranges.size() / 2, ranges.end());
  const double median_range = ranges[ranges.size() / 2];
  if (spacing <= 0) spacing = MedianSpacing(points);
  pixel_ = std::max(pixel_factor * spacing / std::max(median_range, 1e-9), 1e-6);
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  for (const Point& p : points) {
    const Eigen::Vector3d c = axes_ * (p.cast<double>() - origin);
    if (c.z() <= kMinCos * c.norm()) continue;
    umin = std::min(umin, c.x() / c.z()), umax = std::max(umax, c.x() / c.z());
    vmin = std::min(vmin, c.y() / c.z()), vmax = std::max(vmax, c.y() / c.z());
  }
  if (umin > umax) return;
  while ((umax - umin) / pixel_ * (vmax - vmin) / pixel_ > double(kMaxPixels)) pixel_ *= 1.5;
  u0_ = umin - 2 * pixel_, v0_ = vmin - 2 * pixel_;
  width_ = int((umax - umin) / pixel_) + 5;
  height_ = int((vmax - vmin) / pixel_) + 5;
  depth_.assign(size_t(width_) * size_t(height_), std::numeric_limits<float>::infinity());
  for (const Point& p : points) {
    int u, v;
    double depth;
    if (!Pixel(p.cast<double>(), &u, &v, &depth)) continue;
    float& d = depth_[size_t(v) * size_t(width_) + size_t(u)];
    d = std::min(d, float(depth));
  }
}

bool RangeImage::Pixel(const Eigen::Vector3d& p, int* u, int* v, double* depth) const {
  const Eigen::Vector3d c = axes_ * (p - origin_);
  if (c.z() <= kMinCos * c.norm()) return false;
  const double fu = std::floor((c.x() / c.z() - u0_) / pixel_);
  const double fv = std::floor((c.y() / c.z() - v0_) / pixel_);
  if (!(fu >= 0 && fv >= 0 && fu < width_ && fv < height_)) return false;
  *u = int(fu), *v = int(fv), *depth = c.norm();
  return true;
}

RayState RangeImage::Classify(const Eigen::Vector3d& p, double tol) const {
  if (empty()) return RayState::kUnknown;
  int u, v;
  double depth;
  if (!Pixel(p, &u, &v, &depth)) return RayState::kUnknown;
  int seen = 0, behind = 0;
  bool front = false;
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du) {
      const int x = u + du, y = v + dv;
      if (x < 0 || y < 0 || x >= width_ || y >= height_) continue;
      const float d = depth_[size_t(y) * size_t(width_) + size_t(x)];
      if (!std::isfinite(d)) continue;
      ++seen;
      if (d < depth - tol) front = true;
      if (d > depth + tol) ++behind;
    }
  if (front) return RayState::kOccluded;
  if (seen >= 3 && behind == seen) return RayState::kFreeSpace;
  return seen ? RayState::kConsistent : RayState::kUnknown;
}

}  // namespace evorec::detect
