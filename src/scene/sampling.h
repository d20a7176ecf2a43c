// Area-weighted uniform sampling of triangle-mesh surfaces in double precision, from the scene
// generator's own PRNG so the same seed gives the same points everywhere.
#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "core/cloud.h"
#include "scene/random.h"

namespace evorec::scene {

/// Points on a surface, their outward face normals and the index of the face each lies on.
struct SurfaceSamples {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;
  std::vector<uint32_t> faces;
};

/// `count` points, uniform over the surface area. Degenerate faces are never chosen; a mesh
/// without area gives no points.
SurfaceSamples SampleSurface(const Mesh& mesh, size_t count, Rng& rng);

}  // namespace evorec::scene
