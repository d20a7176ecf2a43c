#include "geometry/principal_axes.h"

#include <Eigen/Eigenvalues>

namespace evorec::geometry {

PrincipalFrame PrincipalAxesOf(const std::vector<Point>& points) {
  PrincipalFrame f;
  f.centroid = Centroid(points);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Point& p : points) {
    const Eigen::Vector3d d = p.cast<double>() - f.centroid;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  f.axes = eig.eigenvectors().rowwise().reverse();  // ascending -> largest variance first
  f.spread = eig.eigenvalues().reverse();
  if (!f.axes.allFinite()) f.axes.setIdentity();
  return f;
}

}  // namespace evorec::geometry
