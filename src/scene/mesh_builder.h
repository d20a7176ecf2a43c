// Procedural triangle-mesh primitives for the built-in models: surfaces of revolution, swept
// tubes, boxes and ellipsoids, all with outward-facing (counter-clockwise) triangles.
#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "core/cloud.h"

namespace evorec::scene {

/// A profile point of a surface of revolution about z: radius r >= 0 at height z.
struct ProfilePoint {
  double r;
  double z;
};

/// Appends `src` to `dst` (a union of surfaces; overlapping parts are not trimmed).
void Append(Mesh& dst, const Mesh& src);
/// Surface of revolution of `profile` about the z axis with `segments` steps; r == 0 points
/// become poles. Walk the profile with the solid on the left (bottom centre -> out -> up).
Mesh Revolution(const std::vector<ProfilePoint>& profile, int segments);
/// Circular tube swept along `path` with per-point radius; optional flat caps at both ends.
Mesh Tube(const std::vector<Eigen::Vector3d>& path, const std::vector<double>& radius, int segments,
          bool cap_start, bool cap_end);
/// Straight cylinder from a to b.
Mesh Cylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int segments,
              bool cap_a = true, bool cap_b = true);
/// Axis-aligned box with the given full extents, centred at `center`.
Mesh Box(const Eigen::Vector3d& extent, const Eigen::Vector3d& center);
/// Axis-aligned ellipsoid.
Mesh Ellipsoid(const Eigen::Vector3d& center, const Eigen::Vector3d& radii, int segments);
/// Points of a cubic Bezier curve (count >= 2 samples, endpoints included).
std::vector<Eigen::Vector3d> Bezier(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                    const Eigen::Vector3d& p2, const Eigen::Vector3d& p3, int count);
/// Total surface area and the signed enclosed volume (positive for outward-facing closed meshes).
double SurfaceArea(const Mesh& mesh);
double SignedVolume(const Mesh& mesh);

}  // namespace evorec::scene
