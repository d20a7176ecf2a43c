// Ray-triangle intersection (Moller-Trumbore), one definition for the scene's BVH ray caster and
// its sensor-image occlusion test. Inline: it is the innermost loop of every scan.
#pragma once
#include <Eigen/Geometry>
#include <cmath>

namespace evorec::geometry {

/// |det| below this counts as a ray in the triangle's plane. det = -dir . (e1 x e2), i.e. twice
/// the face's area (m^2) times the cosine between ray and normal: for a centimetre-sized face the
/// ray lies within ~1e-14 rad of the plane, where u, v and t are rounding noise.
inline constexpr double kRayTriangleMinDet = 1e-18;

/// Distance t along dir (unit) from o to the triangle a, a + e1, a + e2 (edges inclusive), or
/// -1 when the ray's line misses it or lies in its plane. t may be <= 0 (behind o): callers set
/// their own near limit.
inline double RayTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& dir,
                          const Eigen::Vector3d& a, const Eigen::Vector3d& e1,
                          const Eigen::Vector3d& e2) {
  const Eigen::Vector3d p = dir.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < kRayTriangleMinDet) return -1.0;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = o - a;
  const double u = s.dot(p) * inv;
  if (u < 0.0 || u > 1.0) return -1.0;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = dir.dot(q) * inv;
  if (v < 0.0 || u + v > 1.0) return -1.0;
  return e2.dot(q) * inv;
}

}  // namespace evorec::geometry
