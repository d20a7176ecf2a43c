// Rigid-body settling with Bullet: convex bodies dropped onto the plane z = 0 and onto each other,
// stepped single-threaded at a fixed time step until at rest, so the same bodies give the same
// poses bit for bit.
#pragma once
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "core/pose.h"

namespace evorec::scene {

/// A closed convex polyhedron: outward triangles, its volume and volume centroid.
struct ConvexHull {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<uint32_t, 3>> faces;
  double volume = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

/// The convex hull of the points (Bullet's btConvexHullComputer, in float; nearly coplanar faces
/// are merged, so points may lie up to ~0.05 mm outside the fanned faces); empty for < 4 points
/// or a flat set.
ConvexHull ComputeHull(const std::vector<Eigen::Vector3d>& points);
/// The hull of the points' support points in `directions` fixed directions (a Fibonacci sphere):
/// at most that many vertices, so contact queries stay cheap on 100k-vertex scans. An inner
/// approximation: exact for boxes, within ~0.3 % of the size for smooth shapes at 256.
ConvexHull SupportHull(const std::vector<Eigen::Vector3d>& points, int directions = 256);
/// Signed distance of p to the hull's surface (negative inside; the largest face-plane
/// distance, exact inside and a lower bound outside).
double HullDistance(const ConvexHull& hull, const Eigen::Vector3d& p);

/// One body: its hull in the body frame (centroid at the origin) and its starting pose.
struct Body {
  ConvexHull hull;
  Pose pose;  ///< body frame -> scene
};

struct SettleOptions {
  double time_step = 1.0 / 240.0;  ///< seconds per step
  int max_steps = 7200;            ///< 30 s of simulated time at most
  int rest_steps = 120;            ///< the window rest is judged on (0.5 s)
  double rest_move = 0.001;        ///< m: at rest when no body moved more in one window ...
  double rest_turn = 0.01;         ///< rad: ... nor turned more
  double friction = 1.0;
  double rolling_friction = 0.003;  ///< m (so spheres and cylinders come to rest)
  double restitution = 0.1;
  double density = 500.0;  ///< kg/m^3 (relative masses only matter)
  /// > 0: the bodies first fall into a square bin of this half-size (walls about the z axis),
  /// which is taken away once they are at rest, so that they settle again as a free pile.
  double bin_half = 0.0;
};

struct SettleResult {
  std::vector<Pose> poses;       ///< body frame -> scene, at the end
  int steps = 0;                 ///< in all (with and without the bin)
  bool at_rest = false;          ///< a window at rest came before max_steps
  double max_penetration = 0.0;  ///< deepest contact between hulls (or a hull and the plane), m
};

/// Drops the bodies under gravity (-z) onto the plane z = 0 (infinite, static).
SettleResult Settle(const std::vector<Body>& bodies, const SettleOptions& options);

}  // namespace evorec::scene
