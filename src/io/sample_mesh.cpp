// Area-weighted uniform surface sampling. Random numbers come from SplitMix64 and are turned
// into doubles by hand (std distributions differ between standard libraries), so a seed gives
// the same samples everywhere.
#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/error.h"
#include "io/cloud_io.h"
#include "core/random.h"

namespace evorec::io {

Cloud SampleMesh(const Mesh& mesh, size_t count, uint64_t seed) {
  std::vector<double> cumulative;
  std::vector<uint32_t> face_of;  // faces with positive area, in order
  cumulative.reserve(mesh.faces.size());
  double total = 0.0;
  for (size_t i = 0; i < mesh.faces.size(); ++i) {
    const auto& f = mesh.faces[i];
    if (f[0] >= mesh.vertices.size() || f[1] >= mesh.vertices.size() || f[2] >= mesh.vertices.size())
      Fail(ExitCode::kDataErr, "mesh face " + std::to_string(i) + " has an out-of-range vertex index");
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>();
    const double area = 0.5 * (mesh.vertices[f[1]].cast<double>() - a)
                                  .cross(mesh.vertices[f[2]].cast<double>() - a)
                                  .norm();
    if (!(area > 0.0) || !std::isfinite(area)) continue;
    total += area;
    cumulative.push_back(total);
    face_of.push_back(uint32_t(i));
  }
  if (count > 0 && face_of.empty())
    Fail(ExitCode::kDataErr, "mesh has no face with a positive, finite area (" +
                                 std::to_string(mesh.faces.size()) +
                                 " faces): nothing to sample; model unusable");
  Cloud cloud;
  cloud.origin = mesh.origin;
  cloud.points.reserve(count);
  cloud.normals.reserve(count);
  SplitMix64 rng(seed);
  for (size_t s = 0; s < count; ++s) {
    const double u = rng.Uniform() * total;
    size_t k = size_t(std::upper_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin());
    k = std::min(k, face_of.size() - 1);
    const auto& f = mesh.faces[face_of[k]];
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[f[2]].cast<double>();
    // sqrt-warped barycentrics are uniform over the triangle.
    const double r1 = std::sqrt(rng.Uniform()), r2 = rng.Uniform();
    const Eigen::Vector3d p = (1.0 - r1) * a + r1 * (1.0 - r2) * b + r1 * r2 * c;
    cloud.points.push_back(p.cast<float>());
    cloud.normals.push_back((b - a).cross(c - a).normalized().cast<float>());
  }
  return cloud;
}

}  // namespace evorec::io
