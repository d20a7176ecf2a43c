// Helpers shared by the target and clutter generators.
#include "scene/scene_common.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "core/error.h"

namespace evorec::scene {

uint64_t StreamSeed(uint64_t seed, uint64_t stream) {
  return seed * 0x9E3779B97F4A7C15ULL + stream * 0xD1B54A32D192ED03ULL;
}

void CheckCommon(size_t points, double noise, double dropout, double voxel) {
  if (points < 3 || points > 50000000)
    Fail(ExitCode::kUsage, "--points " + std::to_string(points) + ": expected 3 .. 5e7");
  if (!(noise >= 0.0 && noise < 1.0))
    Fail(ExitCode::kUsage, "--noise " + std::to_string(noise) + ": expected metres in [0, 1)");
  if (!(dropout >= 0.0 && dropout < 1.0))
    Fail(ExitCode::kUsage, "--dropout " + std::to_string(dropout) + ": expected a fraction in [0, 1)");
  if (!(voxel >= 0.0 && voxel < 10.0))
    Fail(ExitCode::kUsage, "--voxel " + std::to_string(voxel) + ": expected metres in [0, 10) (0 = off)");
}

Points Transformed(const Mesh& mesh, const Pose& pose) {
  Points out;
  out.reserve(mesh.vertices.size());
  for (const Point& v : mesh.vertices) out.push_back(pose * v.cast<double>());
  return out;
}

std::vector<Occlusion> QueryAll(const SensorImage& image, const Points& points,
                                const std::vector<uint32_t>& owners) {
  std::vector<Occlusion> out(points.size());
  for (size_t i = 0; i < points.size(); ++i) out[i] = image.Query(points[i], owners[i]);
  return out;
}

std::vector<size_t> VisibleIndices(const SensorImage& image, const Points& points,
                                   const std::vector<Occlusion>& occlusion, bool nearest_per_bin) {
  std::vector<size_t> keep;
  if (!nearest_per_bin) {
    for (size_t i = 0; i < points.size(); ++i)
      if (occlusion[i].Visible()) keep.push_back(i);
    return keep;
  }
  std::map<int64_t, size_t> best;
  const Eigen::Vector3d& o = image.sensor().origin;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!occlusion[i].Visible()) continue;
    const int64_t bin = image.Bin(points[i]);
    auto it = best.find(bin);
    if (it == best.end())
      best.emplace(bin, i);
    else if ((points[i] - o).squaredNorm() < (points[it->second] - o).squaredNorm())
      it->second = i;
  }
  keep.reserve(best.size());
  for (const auto& [bin, i] : best) keep.push_back(i);
  std::sort(keep.begin(), keep.end());
  return keep;
}

void AddNoise(Points& points, double noise, NoiseKind kind, const Eigen::Vector3d& origin, Rng& rng) {
  if (noise <= 0.0) return;
  if (kind == NoiseKind::kUniform)
    AddUniformNoise(points, noise, rng);
  else
    AddRayNoise(points, origin, noise, rng);
}

nlohmann::ordered_json SensorJson(const RangeSensor& s) {
  nlohmann::ordered_json j;
  j["kind"] = "range";
  j["origin"] = {s.origin.x(), s.origin.y(), s.origin.z()};
  j["look_at"] = {s.look_at.x(), s.look_at.y(), s.look_at.z()};
  j["fov_deg"] = {s.fov_h_deg, s.fov_v_deg};
  j["resolution"] = {s.width, s.height};
  return j;
}

}  // namespace evorec::scene
