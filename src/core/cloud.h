// Value types for point clouds and meshes, and the geometric summaries every layer needs.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace evorec {

using Point = Eigen::Vector3f;

/// A point cloud in metres; `normals` is empty or has one unit normal per point.
struct Cloud {
  std::vector<Point> points;
  std::vector<Point> normals;
  std::optional<Eigen::Vector3d> sensor_origin;  ///< viewpoint, when the file or generator knows it

  size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_normals() const { return !normals.empty() && normals.size() == points.size(); }
};

/// A triangle mesh (faces index `vertices`).
struct Mesh {
  std::vector<Point> vertices;
  std::vector<std::array<uint32_t, 3>> faces;
};

/// Axis-aligned bounds.
struct Bounds {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(0.0);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(0.0);
  Eigen::Vector3d Extent() const { return max - min; }
};

/// Centroid accumulated in double precision (clouds far from the origin stay exact).
Eigen::Vector3d Centroid(const std::vector<Point>& points);
Bounds ComputeBounds(const std::vector<Point>& points);
/// Largest distance between two points: exact for small clouds, a tight approximation
/// (farthest-point sweeps, error < 1e-3 relative in practice) for large ones.
double Diameter(const std::vector<Point>& points);
/// Copy of `cloud` shifted by -offset, computed in double before rounding to float.
Cloud Translated(const Cloud& cloud, const Eigen::Vector3d& offset);

/// Counts of the points DropNonFinite removed.
struct DropCounts {
  size_t nan = 0;
  size_t inf = 0;
};
/// Removes points with a NaN or Inf coordinate (and their normals); returns what was dropped.
DropCounts DropNonFinite(Cloud& cloud);

}  // namespace evorec
