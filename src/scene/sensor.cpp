// The virtual range sensor: triangles binned by (azimuth, elevation); a point is visible when the
// ray from the sensor meets no binned triangle before it (exact self- and mutual occlusion).
#include "scene/sensor.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "geometry/ray_triangle.h"

namespace evorec::scene {
namespace {

constexpr double kDeg = M_PI / 180.0;
// Triangles are split until their edges span < 1.5 degrees, so the bounding box of the
// projected corners (padded by one bin) covers the whole curved projection.
constexpr double kMaxEdgeAngle = 1.5 * kDeg;
constexpr int kMaxSplitDepth = 12;
constexpr int kMaxStraddleDepth = 6;

}  // namespace

SensorImage::SensorImage(const RangeSensor& sensor) : sensor_(sensor) {
  if (!(sensor.fov_h_deg > 0 && sensor.fov_h_deg < 179 && sensor.fov_v_deg > 0 &&
        sensor.fov_v_deg < 179))
    Fail(ExitCode::kUsage, "--fov: expected two angles in (0, 179) degrees");
  if (sensor.width < 1 || sensor.height < 1 || sensor.width > 20000 || sensor.height > 20000)
    Fail(ExitCode::kUsage, "--resolution: expected two bin counts in [1, 20000]");
  forward_ = sensor.look_at - sensor.origin;
  if (forward_.norm() < 1e-9) Fail(ExitCode::kUsage, "sensor origin equals its look-at point");
  forward_.normalize();
  Eigen::Vector3d up_hint = sensor.up;
  if (forward_.cross(up_hint).norm() < 1e-6) up_hint = Eigen::Vector3d::UnitY();
  if (forward_.cross(up_hint).norm() < 1e-6) up_hint = Eigen::Vector3d::UnitX();
  right_ = forward_.cross(up_hint).normalized();
  up_ = right_.cross(forward_);
  half_h_ = sensor.fov_h_deg * kDeg / 2;
  half_v_ = sensor.fov_v_deg * kDeg / 2;
  bin_h_ = 2 * half_h_ / sensor.width;
  bin_v_ = 2 * half_v_ / sensor.height;
  bins_.resize(size_t(sensor.width) * size_t(sensor.height));
}

bool SensorImage::Angles(const Eigen::Vector3d& p, double* az, double* el) const {
  const Eigen::Vector3d d = p - sensor_.origin;
  const double x = d.dot(right_), y = d.dot(up_), z = d.dot(forward_);
  if (z <= 0.0) return false;
  *az = std::atan2(x, z);
  *el = std::atan2(y, std::hypot(x, z));
  return true;
}

int64_t SensorImage::Bin(const Eigen::Vector3d& p) const {
  double az, el;
  if (!Angles(p, &az, &el)) return -1;
  const double col = std::floor((az + half_h_) / bin_h_), row = std::floor((el + half_v_) / bin_v_);
  if (col < 0 || row < 0 || col >= sensor_.width || row >= sensor_.height) return -1;
  return int64_t(row) * sensor_.width + int64_t(col);
}

void SensorImage::AddTriangles(const std::vector<Eigen::Vector3d>& vertices,
                               const std::vector<std::array<uint32_t, 3>>& faces, uint32_t owner) {
  for (const auto& f : faces) Insert(vertices[f[0]], vertices[f[1]], vertices[f[2]], owner, 0);
}

void SensorImage::Insert(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c, uint32_t owner, int depth) {
  double az[3], el[3];
  const Eigen::Vector3d* v[3] = {&a, &b, &c};
  int in_front = 0;
  for (int i = 0; i < 3; ++i) in_front += Angles(*v[i], &az[i], &el[i]) ? 1 : 0;
  if (in_front == 0) return;  // wholly behind the sensor: cannot occlude anything in view
  const bool front = in_front == 3;
  if (!front && depth >= kMaxStraddleDepth) return;
  const auto angle = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    const Eigen::Vector3d dp = (p - sensor_.origin).normalized(), dq = (q - sensor_.origin).normalized();
    return std::acos(std::clamp(dp.dot(dq), -1.0, 1.0));
  };
  const double longest = std::max({angle(a, b), angle(b, c), angle(c, a)});
  if ((!front || longest > kMaxEdgeAngle) && depth < kMaxSplitDepth) {
    // Split at the edge midpoints; a triangle straddling the sensor plane is refined a few
    // times, its pieces in front binned and the rest dropped.
    const Eigen::Vector3d ab = (a + b) / 2, bc = (b + c) / 2, ca = (c + a) / 2;
    Insert(a, ab, ca, owner, depth + 1);
    Insert(ab, b, bc, owner, depth + 1);
    Insert(ca, bc, c, owner, depth + 1);
    Insert(ab, bc, ca, owner, depth + 1);
    return;
  }
  const double lo_h = *std::min_element(az, az + 3), hi_h = *std::max_element(az, az + 3);
  const double lo_v = *std::min_element(el, el + 3), hi_v = *std::max_element(el, el + 3);
  const int c0 = std::max(0, int(std::floor((lo_h + half_h_) / bin_h_)) - 1);
  const int c1 = std::min(sensor_.width - 1, int(std::floor((hi_h + half_h_) / bin_h_)) + 1);
  const int r0 = std::max(0, int(std::floor((lo_v + half_v_) / bin_v_)) - 1);
  const int r1 = std::min(sensor_.height - 1, int(std::floor((hi_v + half_v_) / bin_v_)) + 1);
  if (c0 > c1 || r0 > r1) return;
  const uint32_t id = uint32_t(triangles_.size());
  triangles_.push_back({a, b - a, c - a, owner});
  for (int r = r0; r <= r1; ++r)
    for (int col = c0; col <= c1; ++col) bins_[size_t(r) * sensor_.width + col].push_back(id);
}

Occlusion SensorImage::Query(const Eigen::Vector3d& p, uint32_t owner) const {
  Occlusion out;
  const int64_t bin = Bin(p);
  if (bin < 0) return out;
  out.in_view = true;
  const Eigen::Vector3d d = p - sensor_.origin;
  const double range = d.norm();
  const Eigen::Vector3d dir = d / range;
  // A hit closer than the point by more than a micrometre blocks it; the point's own face
  // meets the ray at the point itself.
  const double limit = range - 1e-6 - 1e-9 * range;
  for (uint32_t id : bins_[size_t(bin)]) {
    const Triangle& t = triangles_[id];
    if ((t.owner == owner ? out.by_self : out.by_other)) continue;
    const double hit = geometry::RayTriangle(sensor_.origin, dir, t.a, t.e1, t.e2);
    if (hit > 0.0 && hit < limit) (t.owner == owner ? out.by_self : out.by_other) = true;
    if (out.by_self && out.by_other) break;
  }
  return out;
}

}  // namespace evorec::scene
