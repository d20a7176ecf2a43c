#include "recognize/icp.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/metrics.h"

namespace evorec::recognize {

double TargetCentricFitness(const NearestIndex& index, const std::vector<Point>& target,
                            const Pose& pose) {
  if (target.empty()) return 0.0;
  // Query in the reference's frame: one inverse transform per target point.
  const Pose inv = pose.Inverse();
  double sum = 0.0;
  for (const Point& p : target) {
    double d2 = 0.0;
    index.Nearest(inv * p.cast<double>(), &d2);
    sum += d2;
  }
  return sum / double(target.size());
}

double InlierFraction(const NearestIndex& index, const std::vector<Point>& target,
                      const Pose& pose, double tau) {
  if (target.empty()) return 0.0;
  const Pose inv = pose.Inverse();
  size_t inliers = 0;
  for (const Point& p : target) inliers += index.Nearest(inv * p.cast<double>(), nullptr, tau) >= 0;
  return double(inliers) / double(target.size());
}

IcpResult RefineIcp(const NearestIndex& index, const std::vector<Point>& reference,
                    const std::vector<Point>& target, const Pose& initial,
                    const IcpOptions& options) {
  IcpResult result{initial, TargetCentricFitness(index, target, initial), 0};
  if (target.size() < 3 || reference.size() < 3) return result;
  const double max_dist = options.max_correspondence > 0 ? options.max_correspondence : 1e300;
  Eigen::Matrix3Xd src(3, target.size()), dst(3, target.size());
  for (int it = 0; it < options.max_iterations; ++it) {
    const Pose inv = result.pose.Inverse();
    Eigen::Index n = 0;
    for (const Point& p : target) {
      double d2 = 0.0;
      const int j = index.Nearest(inv * p.cast<double>(), &d2, max_dist);
      if (j < 0) continue;
      src.col(n) = reference[j].cast<double>();
      dst.col(n) = p.cast<double>();
      ++n;
    }
    if (n < 3) break;
    const Eigen::Matrix4d T = Eigen::umeyama(src.leftCols(n), dst.leftCols(n), false);
    const Pose candidate = Pose::FromMatrix(T);
    const double f = TargetCentricFitness(index, target, candidate);
    result.iterations = it + 1;
    if (!(f < result.fitness)) break;
    const double gain = (result.fitness - f) / std::max(result.fitness, 1e-300);
    result.pose = candidate;
    result.fitness = f;
    if (gain < options.min_improvement) break;
  }
  return result;
}

Eigen::Matrix3d PrincipalAxes(const std::vector<Point>& points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Point& p : points) mean += p.cast<double>();
  if (!points.empty()) mean /= double(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Point& p : points) {
    const Eigen::Vector3d d = p.cast<double>() - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Matrix3d axes = eig.eigenvectors().rowwise().reverse();  // largest variance first
  if (!axes.allFinite()) axes.setIdentity();
  return axes;
}

std::vector<Pose> RotatedStarts(const Pose& pose, const Eigen::Matrix3d& axes,
                                const Eigen::Vector3d& pivot, double step_deg) {
  std::vector<Pose> out;
  if (!(step_deg > 0) || step_deg >= 360) return out;
  const int steps = int(std::floor(360.0 / step_deg + 1e-9));
  for (int a = 0; a < 3; ++a) {
    for (int k = 1; k < steps; ++k) {
      const Eigen::Matrix3d turn =
          Eigen::AngleAxisd(k * step_deg * M_PI / 180.0, axes.col(a).normalized()).toRotationMatrix();
      // p -> R (turn (p - pivot) + pivot) + t: the pivot keeps its place in the target.
      Pose p;
      p.R = pose.R * turn;
      p.t = pose.R * (pivot - turn * pivot) + pose.t;
      out.push_back(p);
    }
  }
  return out;
}

IcpResult GridIcp(const ClosestPointGrid& grid, const std::vector<Point>& reference,
                  const std::vector<Point>& target, const Pose& initial, const IcpOptions& options) {
  IcpResult result{initial, std::numeric_limits<double>::infinity(), 0};
  if (grid.empty() || target.size() < 3 || reference.size() < 3) return result;
  Eigen::Matrix3Xd src(3, target.size()), dst(3, target.size());
  Pose pose = initial;
  for (int it = 0; it <= options.max_iterations; ++it) {
    // One pass: the pairs of `pose` give both its fitness and the next step.
    const Pose inv = pose.Inverse();
    double sum = 0.0;
    Eigen::Index n = 0;
    for (const Point& p : target) {
      const Eigen::Vector3d q = p.cast<double>();
      const int j = grid.Nearest(inv * q);
      const Eigen::Vector3d r = reference[size_t(j)].cast<double>();
      sum += (pose * r - q).squaredNorm();
      src.col(n) = r;
      dst.col(n) = q;
      ++n;
    }
    const double f = sum / double(n);
    if (!(f < result.fitness)) break;
    const double gain = (result.fitness - f) / std::max(f, 1e-300);
    result.pose = pose;
    result.fitness = f;
    result.iterations = it;
    if (it == options.max_iterations || gain < options.min_improvement) break;
    pose = Pose::FromMatrix(Eigen::umeyama(src.leftCols(n), dst.leftCols(n), false));
  }
  return result;
}

IcpResult MultiStartIcp(const NearestIndex& index, const ClosestPointGrid& grid,
                        const std::vector<Point>& reference, const std::vector<Point>& target,
                        const std::vector<Pose>& starts, const MultiStartOptions& options) {
  if (starts.empty()) return IcpResult{Pose(), TargetCentricFitness(index, target, Pose()), 0};
  // Same fractional stride as the recognizer's subsample.
  std::vector<Point> coarse;
  if (options.coarse_points == 0 || target.size() <= options.coarse_points) {
    coarse = target;
  } else {
    const double step = double(target.size()) / double(options.coarse_points);
    for (size_t i = 0; i < options.coarse_points; ++i) coarse.push_back(target[size_t(double(i) * step)]);
  }
  std::vector<IcpResult> runs;
  runs.reserve(starts.size());
  for (const Pose& s : starts)
    runs.push_back(grid.empty() ? RefineIcp(index, reference, coarse, s, options.coarse)
                                : GridIcp(grid, reference, coarse, s, options.coarse));
  std::vector<size_t> order(runs.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return runs[a].fitness < runs[b].fitness; });
  // Polish the best coarse results that are not the same pose twice (converged starts).
  std::vector<Pose> picked;
  IcpResult best{starts.front(), std::numeric_limits<double>::infinity(), 0};
  for (size_t i : order) {
    if (int(picked.size()) >= std::max(1, options.polish)) break;
    const Pose& p = runs[i].pose;
    bool same = false;
    for (const Pose& q : picked)
      same = same || (RotationErrorDeg(p, q) < 2.0 && (p.t - q.t).norm() < 2e-3);
    if (same) continue;
    picked.push_back(p);
    // Grid pairs rank the polished poses (one reference, one grid: the same bias for all).
    const IcpResult fine = grid.empty() ? RefineIcp(index, reference, target, p, options.fine)
                                        : GridIcp(grid, reference, target, p, options.fine);
    if (fine.fitness < best.fitness) best = fine;
  }
  if (options.exact && !grid.empty()) best = RefineIcp(index, reference, target, best.pose, options.fine);
  return best;
}

}  // namespace evorec::recognize
