// Laser scanner and structured-light depth camera. Both first cast the noise-free grid of rays
// (which also counts, per owner, the rays it is first on and the rays it is met by at all), then
// apply their own losses and noise with a fixed number of draws per ray, so the same seed gives
// the same scan.
#include "scene/scanner.h"

#include <algorithm>
#include <cmath>

namespace evorec::scene {
namespace {

constexpr double kDeg = M_PI / 180.0;
// 1 up to full_deg, 0 beyond none_deg, linear in cos(incidence) between.
double ReturnProbability(double cos_incidence, double full_deg, double none_deg) {
  const double c_full = std::cos(full_deg * kDeg), c_none = std::cos(none_deg * kDeg);
  return std::clamp((cos_incidence - c_none) / (c_full - c_none), 0.0, 1.0);
}

nlohmann::ordered_json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

SensorFrame FrameOf(const Viewpoint& v) {
  SensorFrame f;
  f.forward = (v.look_at - v.origin).normalized();
  Eigen::Vector3d r = f.forward.cross(Eigen::Vector3d::UnitZ());
  if (r.norm() < 1e-6) r = Eigen::Vector3d::UnitX();  // looking straight down
  f.right = r.normalized();
  f.down = f.forward.cross(f.right);
  return f;
}

std::vector<RayHit> CastRays(const RayCaster& scene, const Eigen::Vector3d& o,
                             const std::vector<Eigen::Vector3d>& dirs, Scan* scan) {
  std::vector<RayHit> hits(dirs.size());
  std::vector<uint8_t> met;
  scan->visible_rays.assign(scene.owner_count(), 0);
  scan->unoccluded_rays.assign(scene.owner_count(), 0);
  scan->points.assign(scene.owner_count(), 0);
  for (size_t i = 0; i < dirs.size(); ++i) {
    hits[i] = scene.NearestAndMet(o, dirs[i], &met);
    if (hits[i].Hit()) ++scan->visible_rays[hits[i].owner];
    for (uint32_t k = 0; k < met.size(); ++k) scan->unoccluded_rays[k] += met[k];
  }
  return hits;
}

double AxialSigma(const DepthCameraParams& p, double z) {
  return p.noise_a + p.noise_b * (z - p.noise_c) * (z - p.noise_c);
}

double QuantizeDepth(const DepthCameraParams& p, double z) {
  const double bf = p.baseline * p.fx;
  const double steps = std::max(1.0, std::round(bf / z / p.disparity_step));
  return bf / (steps * p.disparity_step);
}

void FitLaserFov(const Viewpoint& view, const std::vector<Eigen::Vector3d>& corners,
                 LaserParams* p) {
  const SensorFrame f = FrameOf(view);
  double az = 0, el = 0;
  for (const auto& c : corners) {
    const Eigen::Vector3d d = c - view.origin;
    const double x = d.dot(f.right), y = -d.dot(f.down), z = d.dot(f.forward);
    az = std::max(az, std::abs(std::atan2(x, z)));
    el = std::max(el, std::abs(std::atan2(y, std::hypot(x, z))));
  }
  p->fov_h_deg = std::min(170.0, 2 * az / kDeg + 2.0);
  p->fov_v_deg = std::min(170.0, 2 * el / kDeg + 2.0);
}

bool LaserSees(const Viewpoint& view, const LaserParams& p, const Eigen::Vector3d& q) {
  const SensorFrame f = FrameOf(view);
  const Eigen::Vector3d d = q - view.origin;
  const double x = d.dot(f.right), y = -d.dot(f.down), z = d.dot(f.forward);
  if (z <= 0) return false;
  // The grid ScanLaser casts: columns from -fov_h/2 rightwards, rows from +fov_v/2 down.
  const int cols = int(std::ceil(p.fov_h_deg / p.step_deg)),
            rows = int(std::ceil(p.fov_v_deg / p.step_deg));
  const double az = std::atan2(x, z) / kDeg, el = std::atan2(y, std::hypot(x, z)) / kDeg;
  return az >= -p.fov_h_deg / 2 && az < -p.fov_h_deg / 2 + cols * p.step_deg &&
         el <= p.fov_v_deg / 2 && el > p.fov_v_deg / 2 - rows * p.step_deg;
}

bool CameraSees(const Viewpoint& view, const DepthCameraParams& p, const Eigen::Vector3d& q) {
  const SensorFrame f = FrameOf(view);
  const Eigen::Vector3d d = q - view.origin;
  const double z = d.dot(f.forward);
  if (z < p.min_range || z > p.max_range) return false;
  const double u = p.fx * d.dot(f.right) / z + p.width / 2.0,
               v = p.fy * d.dot(f.down) / z + p.height / 2.0;
  return u >= 0 && v >= 0 && u < p.width && v < p.height;
}

Scan ScanLaser(const RayCaster& scene, const Viewpoint& view, const LaserParams& p, Rng& rng) {
  const SensorFrame f = FrameOf(view);
  const int cols = int(std::ceil(p.fov_h_deg / p.step_deg)),
            rows = int(std::ceil(p.fov_v_deg / p.step_deg));
  std::vector<Eigen::Vector3d> dirs;
  dirs.reserve(size_t(rows) * size_t(cols));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double az = (-p.fov_h_deg / 2 + (c + 0.5) * p.step_deg) * kDeg;
      const double el = (p.fov_v_deg / 2 - (r + 0.5) * p.step_deg) * kDeg;
      dirs.push_back(std::cos(el) * (std::sin(az) * f.right + std::cos(az) * f.forward) -
                     std::sin(el) * f.down);
    }
  Scan scan;
  const std::vector<RayHit> hits = CastRays(scene, view.origin, dirs, &scan);
  for (size_t i = 0; i < hits.size(); ++i) {
    if (!hits[i].Hit()) continue;
    const double keep = rng.Uniform(), noise = rng.Gaussian();
    const double cos_i = std::abs(hits[i].normal.dot(dirs[i]));
    if (keep >= ReturnProbability(cos_i, p.full_return_deg, p.no_return_deg)) continue;
    const double sigma =
        std::min(p.sigma_max, (p.sigma_base + p.sigma_per_m * hits[i].t) / std::max(cos_i, 0.1));
    scan.cloud.points.push_back(
        (view.origin + (hits[i].t + sigma * noise) * dirs[i]).cast<float>());
    scan.owner.push_back(hits[i].owner);
    ++scan.points[hits[i].owner];
  }
  scan.cloud.sensor_origin = view.origin;
  auto& d = scan.description;
  d["kind"] = "laser";
  d["origin"] = Vec(view.origin);
  d["look_at"] = Vec(view.look_at);
  d["step_deg"] = p.step_deg;
  d["fov_deg"] = {p.fov_h_deg, p.fov_v_deg};
  d["grid"] = {cols, rows};
  d["range_sigma"] = {{"base", p.sigma_base},
                      {"per_m", p.sigma_per_m},
                      {"max", p.sigma_max},
                      {"model", "min(max, (base + per_m * range) / cos(incidence))"}};
  d["returns_deg"] = {{"all_below", p.full_return_deg}, {"none_above", p.no_return_deg}};
  return scan;
}

}  // namespace evorec::scene
