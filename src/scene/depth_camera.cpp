// The structured-light depth camera of scanner.h: a pinhole image whose pixels are missing where
// the ray meets nothing, beyond the range, at grazing incidence or in the projector's shadow;
// depth edges throw some pixels between the two sides (flying pixels); the depth gets axial
// noise growing with depth, then the disparity quantisation.
#include <algorithm>
#include <cmath>
#include <limits>

#include "scene/scanner.h"

namespace evorec::scene {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct Pixel {
  double z = 0.0;  // depth along the optical axis; 0 = no return
  uint32_t owner = kNoOwner;
};

struct Camera : SensorFrame {
  std::vector<Eigen::Vector3d> dirs;  // unit ray per pixel, row-major
};

Camera MakeCamera(const Viewpoint& v, const DepthCameraParams& p) {
  Camera c;
  static_cast<SensorFrame&>(c) = FrameOf(v);
  const double cx = p.width / 2.0, cy = p.height / 2.0;
  c.dirs.reserve(size_t(p.width) * size_t(p.height));
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x)
      c.dirs.push_back(
          (c.forward + (x + 0.5 - cx) / p.fx * c.right + (y + 0.5 - cy) / p.fy * c.down)
              .normalized());
  return c;
}

// The noise-free depth image: returns where the projector also lights the surface, within the
// range, and (with probability falling with incidence) at grazing angles.
std::vector<Pixel> CleanDepth(const RayCaster& scene, const Viewpoint& v,
                              const DepthCameraParams& p, const Camera& cam,
                              const std::vector<RayHit>& hits, Rng& rng) {
  const Eigen::Vector3d projector = v.origin + p.baseline * cam.right;
  const double c_full = std::cos(p.full_return_deg * kDeg),
               c_none = std::cos(p.no_return_deg * kDeg);
  std::vector<Pixel> px(hits.size());
  for (size_t i = 0; i < hits.size(); ++i) {
    const double keep = rng.Uniform();
    if (!hits[i].Hit()) continue;
    const double z = hits[i].t * cam.dirs[i].dot(cam.forward);
    const double cos_i = std::abs(hits[i].normal.dot(cam.dirs[i]));
    if (z < p.min_range || z > p.max_range) continue;
    if (keep >= std::clamp((cos_i - c_none) / (c_full - c_none), 0.0, 1.0)) continue;
    const Eigen::Vector3d point = v.origin + hits[i].t * cam.dirs[i];
    const Eigen::Vector3d to = point - projector;
    const double range = to.norm();
    if (scene.Blocked(projector, to / range, range * (1.0 - 1e-6) - 1e-6)) continue;
    px[i] = {z, hits[i].owner};
  }
  return px;
}

// An edge pixel (a 4-neighbour with a return more than edge_jump away in depth) takes, with
// flying_probability, a depth uniformly between its own and that neighbour's.
void FlyingPixels(std::vector<Pixel>& px, const DepthCameraParams& p, Rng& rng) {
  const std::vector<Pixel> clean = px;
  const int w = p.width, h = p.height;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      const double fly = rng.Uniform(), mix = rng.Uniform();
      if (clean[i].z == 0.0) continue;
      double jump = 0.0;
      for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        const double nz = clean[size_t(ny) * w + nx].z;
        if (nz > 0.0 && std::abs(nz - clean[i].z) > std::abs(jump)) jump = nz - clean[i].z;
      }
      if (std::abs(jump) > p.edge_jump && fly < p.flying_probability)
        px[i].z = clean[i].z + mix * jump;
    }
}

nlohmann::ordered_json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

Scan ScanDepthCamera(const RayCaster& scene, const Viewpoint& v, const DepthCameraParams& p,
                     Rng& rng) {
  const Camera cam = MakeCamera(v, p);
  Scan scan;
  const std::vector<RayHit> hits = CastRays(scene, v.origin, cam.dirs, &scan);
  std::vector<Pixel> px = CleanDepth(scene, v, p, cam, hits, rng);
  FlyingPixels(px, p, rng);
  scan.width = size_t(p.width);
  scan.height = size_t(p.height);
  scan.cloud.points.assign(px.size(), Point(kNaN, kNaN, kNaN));
  scan.owner.assign(px.size(), kNoOwner);
  for (size_t i = 0; i < px.size(); ++i) {
    const double noise = rng.Gaussian();
    if (px[i].z == 0.0) continue;
    const double z = QuantizeDepth(p, px[i].z + AxialSigma(p, px[i].z) * noise);
    scan.cloud.points[i] =
        (v.origin + z / cam.dirs[i].dot(cam.forward) * cam.dirs[i]).cast<float>();
    scan.owner[i] = px[i].owner;
    ++scan.points[px[i].owner];
  }
  scan.cloud.sensor_origin = v.origin;
  auto& d = scan.description;
  d["kind"] = "depth-camera";
  d["origin"] = Vec(v.origin);
  d["look_at"] = Vec(v.look_at);
  d["image"] = {p.width, p.height};
  d["focal_px"] = {p.fx, p.fy};
  d["principal_px"] = {p.width / 2.0, p.height / 2.0};
  d["projector_baseline"] = p.baseline;
  d["disparity_step_px"] = p.disparity_step;
  d["range"] = {p.min_range, p.max_range};
  d["axial_sigma"] = {
      {"a", p.noise_a}, {"b", p.noise_b}, {"c", p.noise_c}, {"model", "a + b (z - c)^2"}};
  d["returns_deg"] = {{"all_below", p.full_return_deg}, {"none_above", p.no_return_deg}};
  d["flying_pixels"] = {{"edge_jump", p.edge_jump}, {"probability", p.flying_probability}};
  return scan;
}

}  // namespace evorec::scene
