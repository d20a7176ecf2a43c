#include "recognize/icp.h"

#include <Eigen/Geometry>
#include <cmath>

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

}  // namespace evorec::recognize
