// The error functions follow the toolkit's definitions; only the code is ours.
#include "eval/bop_metrics.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace evorec::eval {

std::vector<double> BopFractions() {
  std::vector<double> v;
  for (int i = 1; i <= 10; ++i) v.push_back(0.05 * i);
  return v;
}

std::vector<double> MspdThresholdsPx(int image_width) {
  std::vector<double> v;
  for (int i = 1; i <= 10; ++i) v.push_back(5.0 * i * image_width / 640.0);
  return v;
}

std::vector<Pose> SymmetryTransforms(const std::vector<Pose>& discrete,
                                     const std::vector<io::BopContinuousSymmetry>& continuous,
                                     double max_step) {
  std::vector<Pose> disc = {Pose::Identity()};
  disc.insert(disc.end(), discrete.begin(), discrete.end());
  std::vector<Pose> cont;
  for (const io::BopContinuousSymmetry& c : continuous) {
    const int steps = int(std::ceil(M_PI / max_step));
    for (int i = 0; i < steps; ++i) {
      Pose r;
      r.R = Eigen::AngleAxisd(2.0 * M_PI * i / steps, c.axis.normalized()).toRotationMatrix();
      r.t = c.offset - r.R * c.offset;  // rotation about the axis through `offset`
      cont.push_back(r);
    }
  }
  if (cont.empty()) return disc;
  std::vector<Pose> all;
  for (const Pose& d : disc)
    for (const Pose& c : cont) all.push_back(c * d);
  return all;
}

double Mssd(const Pose& est, const Pose& gt, const std::vector<Eigen::Vector3d>& points,
            const std::vector<Pose>& symmetries) {
  double best = std::numeric_limits<double>::infinity();
  for (const Pose& s : symmetries) {
    const Pose g = gt * s;
    double worst = 0;
    for (const Eigen::Vector3d& x : points) {
      worst = std::max(worst, (est * x - g * x).squaredNorm());
      if (worst >= best * best) break;  // this symmetry cannot win any more
    }
    best = std::min(best, std::sqrt(worst));
  }
  return best;
}

namespace {
Eigen::Vector2d Project(const Eigen::Matrix3d& K, const Eigen::Vector3d& p) {
  const Eigen::Vector3d h = K * p;
  return h.head<2>() / h.z();
}
}  // namespace

double Mspd(const Pose& est, const Pose& gt, const Eigen::Matrix3d& K,
            const std::vector<Eigen::Vector3d>& points, const std::vector<Pose>& symmetries) {
  std::vector<Eigen::Vector2d> proj_est;
  proj_est.reserve(points.size());
  for (const Eigen::Vector3d& x : points) proj_est.push_back(Project(K, est * x));
  double best = std::numeric_limits<double>::infinity();
  for (const Pose& s : symmetries) {
    const Pose g = gt * s;
    double worst = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      worst = std::max(worst, (proj_est[i] - Project(K, g * points[i])).squaredNorm());
      if (worst >= best * best) break;
    }
    best = std::min(best, std::sqrt(worst));
  }
  return best;
}

std::vector<double> Vsd(const render::DepthImage& test, const render::DepthImage& est,
                        const render::DepthImage& gt, const Eigen::Matrix3d& K, double delta,
                        const std::vector<double>& taus) {
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  // Visible: the model surface is there and not behind the measurement by more than delta (or
  // nothing was measured). The estimate is also visible wherever the truth is and it has
  // surface (BOP 2019's masks).
  size_t union_count = 0, inter_count = 0;
  std::vector<double> gaps;  // |dist_gt - dist_est| on the intersection
  for (int v = 0; v < test.height; ++v) {
    for (int u = 0; u < test.width; ++u) {
      const size_t i = size_t(v) * test.width + u;
      const double xr = (u - cx) / fx, yr = (v - cy) / fy;
      const double ray = std::sqrt(xr * xr + yr * yr + 1.0);  // depth -> distance along the ray
      const double d_test = test.depth[i] * ray, d_est = est.depth[i] * ray,
                   d_gt = gt.depth[i] * ray;
      const bool vis_gt = d_gt > 0 && (d_test == 0 || d_gt - d_test <= delta);
      const bool vis_est = d_est > 0 && (d_test == 0 || d_est - d_test <= delta || vis_gt);
      if (vis_gt || vis_est) ++union_count;
      if (vis_gt && vis_est) {
        ++inter_count;
        gaps.push_back(std::abs(d_gt - d_est));
      }
    }
  }
  std::vector<double> errors;
  for (double tau : taus) {
    if (union_count == 0) {
      errors.push_back(1.0);
      continue;
    }
    const size_t costly =
        size_t(std::count_if(gaps.begin(), gaps.end(), [&](double g) { return g >= tau; }));
    errors.push_back(double(costly + union_count - inter_count) / double(union_count));
  }
  return errors;
}

}  // namespace evorec::eval
