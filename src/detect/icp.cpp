// Closed-form (Kabsch/Umeyama, no scale) updates; the correspondence radius shrinks over the
// iterations so a coarse PSO pose is pulled in first and then fitted tightly.
#include "detect/icp.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace evorec::detect {

IcpResult RefineIcp(const Cloud& model, const Pose& init, const std::vector<Point>& scene,
                    const GridIndex& grid, const IcpOptions& o) {
  IcpResult r;
  r.pose = init;
  const bool use_normals = o.viewpoint && model.has_normals();
  Eigen::Matrix3Xd src(3, model.size()), dst(3, model.size());
  for (int it = 0; it < o.iterations; ++it) {
    const double f = o.iterations > 1 ? double(it) / double(o.iterations - 1) : 1.0;
    const double max_dist = o.max_dist_start + f * (o.max_dist_end - o.max_dist_start);
    size_t n = 0;
    double sum2 = 0.0;
    for (size_t i = 0; i < model.size(); ++i) {
      const Eigen::Vector3d q = r.pose * model.points[i].cast<double>();
      if (use_normals) {
        const Eigen::Vector3d nrm = r.pose.R * model.normals[i].cast<double>();
        if (nrm.dot(*o.viewpoint - q) <= 0) continue;
      }
      double d2;
      const int j = grid.Nearest(q, max_dist, &d2);
      if (j < 0) continue;
      src.col(n) = q;
      dst.col(n) = scene[j].cast<double>();
      sum2 += d2;
      ++n;
    }
    r.correspondences = n;
    r.rmse = n ? std::sqrt(sum2 / double(n)) : 0.0;
    if (n < 6) break;
    const Eigen::Matrix4d T = Eigen::umeyama(src.leftCols(n), dst.leftCols(n), false);
    Pose step = Pose::FromMatrix(T);
    r.pose = step * r.pose;
    r.iterations = it + 1;
    // Largest displacement the step causes on the correspondences' bounding sphere.
    const Eigen::Vector3d c = src.leftCols(n).rowwise().mean();
    const double radius = (src.leftCols(n).colwise() - c).colwise().norm().maxCoeff();
    const double angle = Eigen::AngleAxisd(step.R).angle();
    if ((step * c - c).norm() + angle * radius < o.min_step && f > 0.5) break;
  }
  return r;
}

}  // namespace evorec::detect
