#include "core/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace evorec {

double RotationErrorDeg(const Pose& est, const Pose& truth) {
  const double c = std::clamp(((est.R.transpose() * truth.R).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

double TranslationError(const Pose& est, const Pose& truth, const Eigen::Vector3d& c) {
  return ((est * c) - (truth * c)).norm();
}

double Add(const Pose& est, const Pose& truth, const std::vector<Point>& model) {
  if (model.empty()) return 0.0;
  double sum = 0.0;
  for (const Point& x : model) sum += (est * x.cast<double>() - truth * x.cast<double>()).norm();
  return sum / double(model.size());
}

double AddS(const Pose& est, const Pose& truth, const std::vector<Point>& model) {
  if (model.empty()) return 0.0;
  // At most 2000 points on each side keeps this O(4e6) even for dense models.
  const size_t stride = std::max<size_t>(1, model.size() / 2000);
  std::vector<Eigen::Vector3d> posed_est;
  for (size_t i = 0; i < model.size(); i += stride) posed_est.push_back(est * model[i].cast<double>());
  double sum = 0.0;
  size_t count = 0;
  for (size_t i = 0; i < model.size(); i += stride) {
    const Eigen::Vector3d a = truth * model[i].cast<double>();
    double best = std::numeric_limits<double>::infinity();
    for (const auto& b : posed_est) best = std::min(best, (a - b).squaredNorm());
    sum += std::sqrt(best);
    ++count;
  }
  return sum / double(count);
}

}  // namespace evorec
