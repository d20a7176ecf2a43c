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
/// Points are float relative to `origin` (double): a point's coordinates in the caller's (file)
/// frame are origin + point. Readers set a non-zero origin only for clouds far from the file's
/// zero (beyond kLargeCoordinate), so that scans at 1e6 m keep sub-millimetre precision; code
/// that mixes two clouds' points must bring them to one origin first (Rebased, Translated).
struct Cloud {
  std::vector<Point> points;
  std::vector<Point> normals;
  std::optional<Eigen::Vector3d> sensor_origin;  ///< viewpoint in the caller's frame (origin folded in), when known
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< what `points` are relative to

  size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_normals() const { return !normals.empty() && normals.size() == points.size(); }
};

/// A triangle mesh (faces index `vertices`); vertices are relative to `origin`, as in Cloud.
struct Mesh {
  std::vector<Point> vertices;
  std::vector<std::array<uint32_t, 3>> faces;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< what `vertices` are relative to
};

/// Coordinates beyond this magnitude (m) are stored relative to a double-precision origin
/// (float keeps ~1 mm only up to ~1e4 m).
inline constexpr double kLargeCoordinate = 1e4;

/// Axis-aligned bounds.
struct Bounds {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(0.0);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(0.0);
  Eigen::Vector3d Extent() const { return max - min; }
};

/// Centroid accumulated in double precision (clouds far from the origin stay exact).
Eigen::Vector3d Centroid(const std::vector<Point>& points);
Bounds ComputeBounds(const std::vector<Point>& points);
/// The same in the caller's frame (the cloud's origin folded in).
Eigen::Vector3d Centroid(const Cloud& cloud);
Bounds ComputeBounds(const Cloud& cloud);
/// Point i in the caller's frame, in double.
inline Eigen::Vector3d Absolute(const Cloud& cloud, size_t i) {
  return cloud.origin + cloud.points[i].cast<double>();
}
/// An origin for these points (caller's frame): zero when the per-axis median of the finite
/// coordinates is within kLargeCoordinate of zero, else that median rounded to whole metres.
/// The median, not the bounds, so that one outlier at 1e30 cannot drag the origin away.
Eigen::Vector3d ChooseOrigin(const std::vector<Eigen::Vector3d>& points);
/// The same points expressed relative to `origin` (each shifted in double, then rounded).
Cloud Rebased(const Cloud& cloud, const Eigen::Vector3d& origin);
Mesh Rebased(const Mesh& mesh, const Eigen::Vector3d& origin);
/// A cloud of these caller's-frame points, relative to ChooseOrigin of them. Coordinates beyond
/// the float range become +-inf (as in any float cloud) and take no part in choosing the origin.
Cloud FromAbsolute(const std::vector<Eigen::Vector3d>& points);
/// Re-expresses the cloud relative to ChooseOrigin of its own points (zero when it is near the
/// frame's zero), so large coordinates stay precise; the points do not move.
Cloud WithAutoOrigin(const Cloud& cloud);
/// Largest distance between two points: exact for small clouds, a tight approximation
/// (farthest-point sweeps, error < 1e-3 relative in practice) for large ones.
double Diameter(const std::vector<Point>& points);
/// Copy of `cloud` moved by -offset (caller's frame: p -> origin + p - offset), with a zero
/// origin: the points become (origin - offset) + p, computed in double before rounding to float.
/// Centring on the cloud's own centroid is therefore exact for clouds far from zero.
Cloud Translated(const Cloud& cloud, const Eigen::Vector3d& offset);

/// Counts of the points DropNonFinite removed.
struct DropCounts {
  size_t nan = 0;
  size_t inf = 0;
};
/// Removes points with a NaN or Inf coordinate (and their normals); returns what was dropped.
DropCounts DropNonFinite(Cloud& cloud);

}  // namespace evorec
