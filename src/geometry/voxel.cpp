#include "geometry/voxel.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace evorec::geometry {

std::vector<std::vector<uint32_t>> VoxelGroups(const std::vector<Eigen::Vector3d>& points,
                                               double voxel, const Eigen::Vector3d& origin) {
  using Key = std::array<int64_t, 3>;
  constexpr double kLimit = 4.6e18;  // int64 range: coordinates beyond it share the end voxel
  std::vector<std::pair<Key, uint32_t>> keyed;
  keyed.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    Key k;
    for (int a = 0; a < 3; ++a)
      k[size_t(a)] =
          int64_t(std::clamp(std::floor((points[i][a] - origin[a]) / voxel), -kLimit, kLimit));
    keyed.push_back({k, uint32_t(i)});
  }
  std::sort(keyed.begin(), keyed.end());  // by voxel, then by index
  std::vector<std::vector<uint32_t>> groups;
  for (size_t j = 0; j < keyed.size(); ++j) {
    if (j == 0 || keyed[j].first != keyed[j - 1].first) groups.emplace_back();
    groups.back().push_back(keyed[j].second);
  }
  return groups;
}

std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points,
                                             double voxel, const Eigen::Vector3d& origin) {
  std::vector<Eigen::Vector3d> out;
  for (const std::vector<uint32_t>& g : VoxelGroups(points, voxel, origin)) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (uint32_t i : g) sum += points[i];
    out.push_back(sum / double(g.size()));
  }
  return out;
}

Cloud VoxelDownsample(const Cloud& cloud, double voxel, std::string* warning) {
  if (cloud.empty() || !(voxel > 0.0) || !std::isfinite(voxel)) return cloud;
  const Bounds b = ComputeBounds(cloud.points);
  const double extent = b.Extent().maxCoeff();
  constexpr double kMaxCells = double(1 << 20);
  if (extent / voxel > kMaxCells) {
    const double grown = extent / kMaxCells;
    if (warning) {  // %g: a 1e-12 voxel once read "voxel 0.000000 m"
      char text[256];
      std::snprintf(text, sizeof text,
                    "voxel %.3g m would need more than 2^20 voxels per axis over an extent of "
                    "%.3g m; using %.3g m (drop far points with --max-range)",
                    voxel, extent, grown);
      *warning = text;
    }
    voxel = grown;
  }
  std::vector<Eigen::Vector3d> rel(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) rel[i] = cloud.points[i].cast<double>() - b.min;
  Cloud out;
  out.sensor_origin = cloud.sensor_origin;
  out.origin = cloud.origin;
  const bool normals = cloud.has_normals();
  for (const std::vector<uint32_t>& g : VoxelGroups(rel, voxel)) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
    for (uint32_t i : g) {
      p += rel[i];
      if (normals) n += cloud.normals[i].cast<double>();
    }
    out.points.push_back((b.min + p / double(g.size())).cast<float>());
    if (normals) {
      const double len = n.norm();
      out.normals.push_back(len > 1e-12 ? Point((n / len).cast<float>()) : Point(0, 0, 1));
    }
  }
  return out;
}

}  // namespace evorec::geometry
