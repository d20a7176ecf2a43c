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

Eigen::Vector3d Centroid(const Cloud& cloud) {
  return cloud.empty() ? cloud.origin : Eigen::Vector3d(cloud.origin + Centroid(cloud.points));
}

Bounds ComputeBounds(const Cloud& cloud) {
  Bounds b = ComputeBounds(cloud.points);
  b.min += cloud.origin;
  b.max += cloud.origin;
  return b;
}

namespace {
// Per-axis median of the finite points (zero when there are none).
template <typename Get>
Eigen::Vector3d FiniteMedian(size_t n, Get get) {
  Eigen::Vector3d median = Eigen::Vector3d::Zero();
  std::vector<double> axis;
  axis.reserve(n);
  for (int a = 0; a < 3; ++a) {
    axis.clear();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d p = get(i);
      if (p.array().isFinite().all()) axis.push_back(p[a]);
    }
    if (axis.empty()) return Eigen::Vector3d::Zero();
    std::nth_element(axis.begin(), axis.begin() + long(axis.size() / 2), axis.end());
    median[a] = axis[axis.size() / 2];
  }
  return median;
}

Eigen::Vector3d OriginNear(const Eigen::Vector3d& median) {
  if (!(median.cwiseAbs().maxCoeff() > kLargeCoordinate)) return Eigen::Vector3d::Zero();
  return Eigen::Vector3d(std::round(median.x()), std::round(median.y()), std::round(median.z()));
}
}  // namespace

Eigen::Vector3d ChooseOrigin(const std::vector<Eigen::Vector3d>& points) {
  return OriginNear(FiniteMedian(points.size(), [&](size_t i) { return points[i]; }));
}

namespace {
// double -> float without undefined behaviour: beyond the float range gives +-inf.
float Narrow(double d) {
  constexpr double kMax = 3.4028234663852886e38;
  return d > kMax ? INFINITY : d < -kMax ? -INFINITY : float(d);
}

void Shift(std::vector<Point>& points, const Eigen::Vector3d& delta) {
  if (delta.isZero()) return;
  for (Point& p : points)
    for (int a = 0; a < 3; ++a) p[a] = Narrow(double(p[a]) + delta[a]);
}
}  // namespace

Cloud FromAbsolute(const std::vector<Eigen::Vector3d>& points) {
  Cloud out;
  // Coordinates beyond the float range become +-inf like any float cloud's (and so cannot
  // choose the origin).
  out.origin = OriginNear(FiniteMedian(points.size(), [&](size_t i) {
    const Eigen::Vector3d& p = points[i];
    return p.cwiseAbs().maxCoeff() > 3.4028234663852886e38 ? Eigen::Vector3d::Constant(INFINITY) : p;
  }));
  out.points.resize(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const double d = points[i][a];
      out.points[i][a] = std::abs(d) > 3.4028234663852886e38 ? Narrow(d) : Narrow(d - out.origin[a]);
    }
  return out;
}

Cloud Rebased(const Cloud& cloud, const Eigen::Vector3d& origin) {
  Cloud out = cloud;
  Shift(out.points, cloud.origin - origin);
  out.origin = origin;
  return out;
}

Mesh Rebased(const Mesh& mesh, const Eigen::Vector3d& origin) {
  Mesh out = mesh;
  Shift(out.vertices, mesh.origin - origin);
  out.origin = origin;
  return out;
}

Cloud WithAutoOrigin(const Cloud& cloud) {
  const Eigen::Vector3d origin = OriginNear(
      FiniteMedian(cloud.size(), [&](size_t i) { return Absolute(cloud, i); }));
  if (origin == cloud.origin) return cloud;
  return Rebased(cloud, origin);
}

Cloud Translated(const Cloud& cloud, const Eigen::Vector3d& offset) {
  Cloud out = cloud;
  Shift(out.points, cloud.origin - offset);
  out.origin.setZero();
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
