// Area-weighted surface sampling: a face by its cumulative area, then a uniform barycentric point.
#include "scene/sampling.h"

#include <algorithm>
#include <cmath>

namespace evorec::scene {

SurfaceSamples SampleSurface(const Mesh& mesh, size_t count, Rng& rng) {
  SurfaceSamples out;
  std::vector<double> cdf;
  cdf.reserve(mesh.faces.size());
  double total = 0.0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(),
                          c = mesh.vertices[f[2]].cast<double>();
    total += 0.5 * (b - a).cross(c - a).norm();
    cdf.push_back(total);
  }
  if (total <= 0.0) return out;
  out.points.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const double u = rng.Uniform() * total;
    // First face whose cumulative area exceeds u; zero-area faces are skipped by upper_bound.
    const size_t k = std::min<size_t>(size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()),
                                      cdf.size() - 1);
    const auto& f = mesh.faces[k];
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(),
                          c = mesh.vertices[f[2]].cast<double>();
    // Uniform barycentric coordinates (the square-root trick).
    const double r1 = std::sqrt(rng.Uniform()), r2 = rng.Uniform();
    out.points.push_back((1 - r1) * a + r1 * (1 - r2) * b + r1 * r2 * c);
    out.normals.push_back((b - a).cross(c - a).normalized());
    out.faces.push_back(uint32_t(k));
  }
  return out;
}

}  // namespace evorec::scene
