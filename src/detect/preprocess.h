// Scene preprocessing in plain C++ (no PCL): range and crop filters, a point-count cap,
// dominant-plane removal by seeded RANSAC, statistical outlier removal, clustering (voxel grids
// and normals are src/geometry's).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/cloud.h"

namespace evorec::detect {

/// Keeps the points (and normals) whose flag is true.
Cloud Select(const Cloud& cloud, const std::vector<bool>& keep);
/// Keeps points within `max_range` of `origin` (caller's frame: the cloud's origin folded in);
/// returns how many were dropped.
size_t DropBeyondRange(Cloud& cloud, const Eigen::Vector3d& origin, double max_range);
/// Keeps points inside the axis-aligned box [min, max] (caller's frame).
size_t CropBox(Cloud& cloud, const Bounds& box);

/// Flying pixels of an organized depth image (`width` x `height` points, row-major, non-finite
/// where there is no return; caller's-frame `viewpoint`): a point with at least two finite
/// 8-neighbours of which fewer than two lie across the ray through it (the segment to them more
/// than `max_angle_deg` from the ray) hangs between the two sides of a depth edge and is
/// dropped: set to NaN, so that the grid stays for SmoothDepth. A point on a real surface, even
/// at grazing incidence or on an edge or corner, has several neighbours across the ray.
/// Nothing happens when width * height != size. Returns how many were dropped.
size_t DropFlyingPixels(Cloud& cloud, size_t width, size_t height, const Eigen::Vector3d& viewpoint,
                        double max_angle_deg);

/// Edge-preserving smoothing of an organized depth image (as DropFlyingPixels): each point moves
/// along its own ray to the mean range of the points of its (2 radius + 1)^2 pixel window whose
/// range is within `relative_tolerance` x its own (the same surface; a depth edge's other side
/// is farther). A structured-light camera's axial noise and disparity steps are several pixel
/// spacings deep; averaging them flattens the surface that normals, FPFH and ICP see. Nothing
/// happens when width * height != size. Returns how many points moved.
size_t SmoothDepth(Cloud& cloud, size_t width, size_t height, const Eigen::Vector3d& viewpoint,
                   int radius, double relative_tolerance);

/// Voxel-downsamples with a voxel chosen so that at most about `max_points` remain.
Cloud DownsampleTo(const Cloud& cloud, size_t max_points);

/// A plane n.p + d = 0 with unit n.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  size_t inliers = 0;
  double Distance(const Eigen::Vector3d& p) const { return normal.dot(p) + d; }
};
struct PlaneOptions {
  double threshold = 0.01;  ///< inlier distance (m)
  int iterations = 300;
  uint64_t seed = 1;
  double min_fraction = 0.05;  ///< no plane when fewer inliers than this fraction of the cloud
};
/// Dominant plane by RANSAC (deterministic for a seed), refined by least squares on its inliers.
std::optional<Plane> FindDominantPlane(const Cloud& cloud, const PlaneOptions& options);
/// Removes the dominant plane's inliers; returns the plane when one was found.
std::optional<Plane> RemoveDominantPlane(Cloud& cloud, const PlaneOptions& options);

/// Removes points whose mean distance to their k neighbours exceeds mean + std_mul * stddev
/// (over all points); returns how many were removed.
size_t StatisticalOutlierRemoval(Cloud& cloud, int k = 16, double std_mul = 1.0);

/// Connected components of points closer than `tolerance`; clusters with fewer than
/// `min_points` are dropped. Largest first; each lists point indices.
std::vector<std::vector<int>> EuclideanClusters(const std::vector<Point>& points, double tolerance,
                                                size_t min_points);

/// Smooth-surface segments by region growing: neighbours within `radius` whose normals differ
/// by less than `max_angle_deg` (either orientation) share a segment, so a crease or a depth
/// step between two touching objects separates them. One label per point, 0-based.
std::vector<int> SmoothSegments(const std::vector<Point>& points, const std::vector<Point>& normals,
                                double radius, double max_angle_deg);

}  // namespace evorec::detect
