// Occlusion seen from a sensor: a flat board between the sensor and the object hides every point
// whose ray from the sensor passes through it (a view, unlike OcclusionKeep's percentile slab).
#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "scene/degrade.h"

namespace evorec::scene {

/// The points a board leaves and the board itself.
struct RayCut {
  std::vector<size_t> keep;  ///< indices of the points the board does not hide, in order
  /// The board's corners (scene frame, counter-clockwise seen from the sensor); empty when it
  /// hides nothing. Triangles (0, 1, 2) and (0, 2, 3).
  std::vector<Eigen::Vector3d> board;
};

/// Hides round(fraction * n) of `points` behind a board perpendicular to the optical axis
/// (origin -> look_at) halfway between the origin and the nearest point: a half-plane whose
/// straight edge runs across the image, its inward normal at `angle_rad` from the image's x
/// axis (image x = forward x up), placed so that it covers exactly the points whose tangent
/// coordinates lie furthest along that normal (ties by index; points behind the sensor are never
/// hidden). Every hidden point lies behind the board along its ray, every kept one outside it.
RayCut RayCutKeep(const Points& points, const Eigen::Vector3d& origin,
                  const Eigen::Vector3d& look_at, const Eigen::Vector3d& up, double fraction,
                  double angle_rad);

}  // namespace evorec::scene
