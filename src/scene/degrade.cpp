// Degradations of simulated scans; every random draw comes from the caller's Rng stream.
#include "scene/degrade.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace evorec::scene {

std::vector<size_t> OcclusionKeep(const Points& points, int axis, double fraction) {
  std::vector<size_t> order(points.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return points[a][axis] < points[b][axis]; });
  const size_t remove = size_t(std::llround(std::clamp(fraction, 0.0, 1.0) * double(points.size())));
  order.resize(points.size() - remove);
  std::sort(order.begin(), order.end());  // keep the original order of the survivors
  return order;
}

std::vector<size_t> DropoutKeep(size_t count, double fraction, Rng& rng) {
  std::vector<size_t> keep;
  for (size_t i = 0; i < count; ++i)
    if (rng.Uniform() >= fraction) keep.push_back(i);
  return keep;
}

void AddUniformNoise(Points& points, double range, Rng& rng) {
  for (auto& p : points)
    for (int k = 0; k < 3; ++k) p[k] += rng.Uniform(-range, range);
}

void AddRayNoise(Points& points, const Eigen::Vector3d& origin, double sigma, Rng& rng) {
  for (auto& p : points) {
    const Eigen::Vector3d d = p - origin;
    const double n = d.norm();
    const double g = rng.Gaussian() * sigma;
    if (n > 0.0) p += d / n * g;
  }
}

}  // namespace evorec::scene
