// Preprocessing filters. Everything is computed in double relative to the cloud's bounds so a
// scene far from the origin (1e6 m) filters exactly like one at the origin.
#include "detect/preprocess.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "core/random.h"
#include "detect/grid_index.h"
#include "geometry/voxel.h"

namespace evorec::detect {

Cloud Select(const Cloud& cloud, const std::vector<bool>& keep) {
  Cloud out;
  out.sensor_origin = cloud.sensor_origin;
  out.origin = cloud.origin;
  const bool normals = cloud.has_normals();
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!keep[i]) continue;
    out.points.push_back(cloud.points[i]);
    if (normals) out.normals.push_back(cloud.normals[i]);
  }
  return out;
}

size_t DropBeyondRange(Cloud& cloud, const Eigen::Vector3d& origin, double max_range) {
  std::vector<bool> keep(cloud.size());
  size_t dropped = 0;
  const Eigen::Vector3d centre = origin - cloud.origin;  // into the points' frame
  for (size_t i = 0; i < cloud.size(); ++i) {
    keep[i] = (cloud.points[i].cast<double>() - centre).norm() <= max_range;
    dropped += !keep[i];
  }
  if (dropped) cloud = Select(cloud, keep);
  return dropped;
}

size_t CropBox(Cloud& cloud, const Bounds& box) {
  std::vector<bool> keep(cloud.size());
  size_t dropped = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = Absolute(cloud, i);
    keep[i] = (p.array() >= box.min.array()).all() && (p.array() <= box.max.array()).all();
    dropped += !keep[i];
  }
  if (dropped) cloud = Select(cloud, keep);
  return dropped;
}

size_t DropFlyingPixels(Cloud& cloud, size_t width, size_t height, const Eigen::Vector3d& viewpoint,
                        double max_angle_deg) {
  if (width == 0 || height == 0 || width * height != cloud.size() || max_angle_deg <= 0) return 0;
  const double cos_max = std::cos(max_angle_deg * M_PI / 180.0);
  const Eigen::Vector3d eye = viewpoint - cloud.origin;  // into the points' frame
  std::vector<bool> flying(cloud.size(), false);
  size_t dropped = 0;
  for (size_t y = 0; y < height; ++y)
    for (size_t x = 0; x < width; ++x) {
      const Point& p = cloud.points[y * width + x];
      if (!p.allFinite()) continue;
      const Eigen::Vector3d ray = (p.cast<double>() - eye).normalized();
      // Of the 8 image neighbours with a return, those across the ray (on a surface with p).
      int neighbours = 0, across = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx == 0 && dy == 0) || (x == 0 && dx < 0) || (y == 0 && dy < 0) ||
              (x + 1 == width && dx > 0) || (y + 1 == height && dy > 0))
            continue;
          const Point& q = cloud.points[(y + dy) * width + (x + dx)];
          if (!q.allFinite()) continue;
          const Eigen::Vector3d d = (q - p).cast<double>();
          ++neighbours;
          across += std::abs(d.dot(ray)) <= cos_max * d.norm();
        }
      if (neighbours >= 2 && across < 2) flying[y * width + x] = true, ++dropped;
    }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < cloud.size(); ++i)
    if (flying[i]) cloud.points[i] = Point(nan, nan, nan);
  return dropped;
}

size_t SmoothDepth(Cloud& cloud, size_t width, size_t height, const Eigen::Vector3d& viewpoint,
                   int radius, double relative_tolerance) {
  if (width == 0 || height == 0 || width * height != cloud.size() || radius <= 0) return 0;
  const Eigen::Vector3d eye = viewpoint - cloud.origin;  // into the points' frame
  std::vector<double> range(cloud.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < cloud.size(); ++i)
    if (cloud.points[i].allFinite()) range[i] = (cloud.points[i].cast<double>() - eye).norm();
  size_t moved = 0;
  const int64_t w = int64_t(width), h = int64_t(height);
  for (int64_t y = 0; y < h; ++y)
    for (int64_t x = 0; x < w; ++x) {
      const size_t i = size_t(y * w + x);
      const double r = range[i];
      if (!std::isfinite(r) || r <= 0) continue;
      // Neighbours on the same surface only: a depth edge's other side is farther than this.
      const double tol = relative_tolerance * r;
      double sum = 0.0;
      int n = 0;
      for (int64_t v = std::max<int64_t>(0, y - radius); v <= std::min(h - 1, y + radius); ++v)
        for (int64_t u = std::max<int64_t>(0, x - radius); u <= std::min(w - 1, x + radius); ++u) {
          const double q = range[size_t(v * w + u)];
          if (std::isfinite(q) && std::abs(q - r) <= tol) sum += q, ++n;
        }
      if (n < 2) continue;
      const Eigen::Vector3d ray = (cloud.points[i].cast<double>() - eye) / r;
      cloud.points[i] = (eye + ray * (sum / n)).cast<float>();
      ++moved;
    }
  return moved;
}

Cloud DownsampleTo(const Cloud& cloud, size_t max_points) {
  if (cloud.size() <= max_points || max_points == 0) return cloud;
  double voxel = std::max(MedianSpacing(cloud.points), 1e-6);
  Cloud out = cloud;
  // Surface clouds: the point count falls roughly with the square of the voxel size.
  for (int i = 0; i < 30 && out.size() > max_points; ++i) {
    voxel *= std::max(1.05, std::sqrt(double(out.size()) / double(max_points)));
    out = geometry::VoxelDownsample(cloud, voxel);
  }
  return out;
}

namespace {

// Least-squares plane through the given points (relative to `ref` for precision).
Plane FitPlane(const Cloud& cloud, const std::vector<int>& idx, const Eigen::Vector3d& ref) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : idx) mean += cloud.points[i].cast<double>() - ref;
  mean /= double(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d d = cloud.points[i].cast<double>() - ref - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Plane p;
  p.normal = eig.eigenvectors().col(0).normalized();
  p.d = -p.normal.dot(mean + ref);
  return p;
}

std::vector<int> PlaneInliers(const Cloud& cloud, const Plane& plane, double threshold) {
  std::vector<int> idx;
  for (size_t i = 0; i < cloud.size(); ++i)
    if (std::abs(plane.Distance(cloud.points[i].cast<double>())) <= threshold)
      idx.push_back(int(i));
  return idx;
}

}  // namespace

std::optional<Plane> FindDominantPlane(const Cloud& cloud, const PlaneOptions& options) {
  const size_t n = cloud.size();
  if (n < 3) return std::nullopt;
  // Hypotheses are scored on a fixed subsample; the winner is refined on every point.
  const size_t step = std::max<size_t>(1, n / 4000);
  const Eigen::Vector3d ref = cloud.points[0].cast<double>();
  SplitMix64 rng(options.seed ^ 0x9e3779b97f4a7c15ULL);
  Plane best;
  size_t best_count = 0;
  for (int it = 0; it < options.iterations; ++it) {
    const size_t i = rng.Below(n), j = rng.Below(n), k = rng.Below(n);
    const Eigen::Vector3d a = cloud.points[i].cast<double>() - ref;
    const Eigen::Vector3d b = cloud.points[j].cast<double>() - ref;
    const Eigen::Vector3d c = cloud.points[k].cast<double>() - ref;
    Eigen::Vector3d normal = (b - a).cross(c - a);
    const double len = normal.norm();
    if (!(len > 1e-12)) continue;
    Plane p;
    p.normal = normal / len;
    p.d = -p.normal.dot(a + ref);
    size_t count = 0;
    for (size_t s = 0; s < n; s += step)
      count += std::abs(p.Distance(cloud.points[s].cast<double>())) <= options.threshold;
    if (count > best_count) best_count = count, best = p;
  }
  if (best_count < 3) return std::nullopt;
  for (int refine = 0; refine < 2; ++refine) {
    const std::vector<int> idx = PlaneInliers(cloud, best, options.threshold);
    if (idx.size() < 3) break;
    best = FitPlane(cloud, idx, ref);
  }
  best.inliers = PlaneInliers(cloud, best, options.threshold).size();
  if (double(best.inliers) < options.min_fraction * double(n)) return std::nullopt;
  return best;
}

std::optional<Plane> RemoveDominantPlane(Cloud& cloud, const PlaneOptions& options) {
  std::optional<Plane> plane = FindDominantPlane(cloud, options);
  if (!plane) return plane;
  std::vector<bool> keep(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i)
    keep[i] = std::abs(plane->Distance(cloud.points[i].cast<double>())) > options.threshold;
  cloud = Select(cloud, keep);
  return plane;
}

size_t StatisticalOutlierRemoval(Cloud& cloud, int k, double std_mul) {
  const size_t n = cloud.size();
  if (n <= size_t(k)) return 0;
  const double spacing = std::max(MedianSpacing(cloud.points), 1e-9);
  GridIndex grid(cloud.points, spacing * std::sqrt(double(k)));
  std::vector<double> mean_dist(n, 0.0);
  std::vector<std::pair<double, int>> nn;
  for (size_t i = 0; i < n; ++i) {
    grid.Knn(cloud.points[i].cast<double>(), k + 1, nn, 3);
    double sum = 0.0;
    int used = 0;
    for (const auto& [d2, j] : nn)
      if (size_t(j) != i) sum += std::sqrt(d2), ++used;
    // Points without neighbours inside the searched rings are as isolated as it gets.
    mean_dist[i] = used ? sum / used : std::numeric_limits<double>::infinity();
  }
  double sum = 0.0, sum2 = 0.0;
  size_t finite = 0;
  for (double d : mean_dist)
    if (std::isfinite(d)) sum += d, sum2 += d * d, ++finite;
  if (!finite) return 0;
  const double mu = sum / finite;
  const double sigma = std::sqrt(std::max(0.0, sum2 / finite - mu * mu));
  const double limit = mu + std_mul * sigma;
  std::vector<bool> keep(n);
  size_t removed = 0;
  for (size_t i = 0; i < n; ++i) {
    keep[i] = mean_dist[i] <= limit;
    removed += !keep[i];
  }
  if (removed) cloud = Select(cloud, keep);
  return removed;
}

std::vector<std::vector<int>> EuclideanClusters(const std::vector<Point>& points, double tolerance,
                                                size_t min_points) {
  std::vector<std::vector<int>> clusters;
  if (points.empty()) return clusters;
  GridIndex grid(points, tolerance);
  std::vector<bool> seen(points.size(), false);
  std::vector<int> frontier, near;
  for (size_t s = 0; s < points.size(); ++s) {
    if (seen[s]) continue;
    std::vector<int> cluster{int(s)};
    seen[s] = true;
    frontier.assign(1, int(s));
    while (!frontier.empty()) {
      const int i = frontier.back();
      frontier.pop_back();
      grid.Radius(points[i].cast<double>(), tolerance, near);
      for (int j : near)
        if (!seen[j]) seen[j] = true, cluster.push_back(j), frontier.push_back(j);
    }
    if (cluster.size() >= min_points) clusters.push_back(std::move(cluster));
  }
  std::stable_sort(clusters.begin(), clusters.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return clusters;
}

std::vector<int> SmoothSegments(const std::vector<Point>& points, const std::vector<Point>& normals,
                                double radius, double max_angle_deg) {
  std::vector<int> label(points.size(), -1);
  if (points.empty()) return label;
  const GridIndex grid(points, radius);
  const float min_cos = float(std::cos(max_angle_deg * M_PI / 180.0));
  std::vector<int> frontier, near;
  int next = 0;
  for (size_t s = 0; s < points.size(); ++s) {
    if (label[s] >= 0) continue;
    label[s] = next;
    frontier.assign(1, int(s));
    while (!frontier.empty()) {
      const int i = frontier.back();
      frontier.pop_back();
      grid.Radius(points[size_t(i)].cast<double>(), radius, near);
      for (int j : near)
        if (label[size_t(j)] < 0 && std::abs(normals[size_t(i)].dot(normals[size_t(j)])) >= min_cos)
          label[size_t(j)] = next, frontier.push_back(j);
    }
    ++next;
  }
  return label;
}

}  // namespace evorec::detect
