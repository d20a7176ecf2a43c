#include "core/cloud.h"

#include <algorithm>
#include <cmath>

namespace evorec {

Eigen::Vector3d Centroid(const std::vector<Point>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Point& p : points) sum += p.cast<double>();
  return points.empty() ? sum : Eigen::Vector3d(sum / double(points.size()));
}

Bounds ComputeBounds(const std::vector<Point>& points) {
  Bounds b;
  if (points.empty()) return b;
  b.min = b.max = points.front().cast<double>();
  for (const Point& p : points) {
    b.min = b.min.cwiseMin(p.cast<double>());
    b.max = b.max.cwiseMax(p.cast<double>());
  }
  return b;
}

double Diameter(const std::vector<Point>& points) {
  const size_t n = points.size();
  if (n < 2) return 0.0;
  auto dist = [&](size_t i, size_t j) { return (points[i] - points[j]).cast<double>().norm(); };
  double best = 0.0;
  if (n <= 2048) {
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 1; j < n; ++j) best = std::max(best, dist(i, j));
    return best;
  }
  // Repeated farthest-point sweeps from several starts converge to (nearly) the diameter.
  for (size_t start : {size_t(0), n / 3, 2 * n / 3}) {
    size_t a = start;
    for (int sweep = 0; sweep < 4; ++sweep) {
      size_t far = a;
      double d_far = 0.0;
      for (size_t j = 0; j < n; ++j) {
        double d = dist(a, j);
        if (d > d_far) d_far = d, far = j;
      }
      best = std::max(best, d_far);
      a = far;
    }
  }
  return best;
}

Cloud Translated(const Cloud& cloud, const Eigen::Vector3d& offset) {
  Cloud out = cloud;
  for (Point& p : out.points) p = (p.cast<double>() - offset).cast<float>();
  if (out.sensor_origin) *out.sensor_origin -= offset;
  return out;
}

DropCounts DropNonFinite(Cloud& cloud) {
  DropCounts counts;
  const bool normals = cloud.has_normals();
  size_t w = 0;
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    const Point& p = cloud.points[i];
    if (p.array().isNaN().any()) {
      ++counts.nan;
      continue;
    }
    if (!p.array().isFinite().all()) {
      ++counts.inf;
      continue;
    }
    cloud.points[w] = p;
    if (normals) cloud.normals[w] = cloud.normals[i];
    ++w;
  }
  cloud.points.resize(w);
  if (normals) cloud.normals.resize(w);
  return counts;
}

}  // namespace evorec
