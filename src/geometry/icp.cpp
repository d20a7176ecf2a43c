// The pairing pass at a pose gives both its fitness and the next step's pairs, so a run costs
// one pass per step tried.
#include "geometry/icp.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace evorec::geometry {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The pairs of one pass: moving model points in the model frame, their partners and (for
/// point-to-plane) the partners' normals in the target frame.
struct Pairs {
  Eigen::Matrix3Xd src, dst, nrm;
  Eigen::Index n = 0;
  double sum2 = 0.0;  ///< of the pair distances
  double Fitness() const { return n > 0 ? sum2 / double(n) : kInf; }
};

class Pairer {
 public:
  Pairer(const IcpInput& in, const IcpOptions& o) : in_(in), o_(o) {
    const size_t cap = o.pairing == Pairing::kTargetToModel ? in.target.size() : in.model.size();
    pairs_.src.resize(3, Eigen::Index(cap));
    pairs_.dst.resize(3, Eigen::Index(cap));
    if (o.metric == IcpMetric::kPointToPlane) pairs_.nrm.resize(3, Eigen::Index(cap));
  }
  /// Radius of iteration `it` (NeighbourSearch::kUnbounded without a schedule).
  double RadiusAt(int it) const {
    if (!(o_.radius_start > 0) && !(o_.radius_end > 0)) return NeighbourSearch::kUnbounded;
    const double f = o_.max_iterations > 1 ? double(it) / double(o_.max_iterations - 1) : 1.0;
    return o_.radius_start + f * (o_.radius_end - o_.radius_start);
  }
  const Pairs& Pass(const Pose& pose, double radius) {
    pairs_.n = 0;
    pairs_.sum2 = 0.0;
    if (o_.pairing == Pairing::kTargetToModel)
      TargetToModel(pose, radius);
    else
      ModelToTarget(pose, radius);
    return pairs_;
  }

 private:
  // Queries in the model's frame: one inverse transform per target point.
  void TargetToModel(const Pose& pose, double radius) {
    const Pose inv = pose.Inverse();
    if (o_.grid) return GridTargetToModel(pose, inv);
    for (const Point& p : in_.target) {
      const Eigen::Vector3d q = p.cast<double>();
      double d2 = 0.0;
      const int j = o_.grid ? o_.grid->Nearest(inv * q) : in_.search->Nearest(inv * q, &d2, radius);
      if (j < 0) continue;
      const Eigen::Vector3d r = in_.model[size_t(j)].cast<double>();
      if (o_.grid) d2 = (pose * r - q).squaredNorm();
      const Eigen::Index n = pairs_.n++;
      pairs_.src.col(n) = r;
      pairs_.dst.col(n) = q;
      if (pairs_.nrm.size())
        pairs_.nrm.col(n) = pose.R * (*in_.model_normals)[size_t(j)].cast<double>();
      pairs_.sum2 += d2;
    }
  }
  // The same pairs from the grid's batch lookup.
  void GridTargetToModel(const Pose& pose, const Pose& inv) {
    o_.grid->NearestAll(inv, in_.target, nearest_);
    for (size_t i = 0; i < in_.target.size(); ++i) {
      const int j = nearest_[i];
      if (j < 0) continue;
      const Eigen::Vector3d q = in_.target[i].cast<double>();
      const Eigen::Vector3d r = in_.model[size_t(j)].cast<double>();
      const Eigen::Index n = pairs_.n++;
      pairs_.src.col(n) = r;
      pairs_.dst.col(n) = q;
      if (pairs_.nrm.size())
        pairs_.nrm.col(n) = pose.R * (*in_.model_normals)[size_t(j)].cast<double>();
      pairs_.sum2 += (pose * r - q).squaredNorm();
    }
  }
  void ModelToTarget(const Pose& pose, double radius) {
    const bool visible = o_.viewpoint && in_.model_normals;
    for (size_t i = 0; i < in_.model.size(); ++i) {
      const Eigen::Vector3d r = in_.model[i].cast<double>();
      const Eigen::Vector3d q = pose * r;
      if (visible && (pose.R * (*in_.model_normals)[i].cast<double>()).dot(*o_.viewpoint - q) <= 0)
        continue;
      double d2 = 0.0;
      const int j = o_.grid ? o_.grid->Nearest(q) : in_.search->Nearest(q, &d2, radius);
      if (j < 0) continue;
      const Eigen::Vector3d t = in_.target[size_t(j)].cast<double>();
      if (o_.grid) d2 = (q - t).squaredNorm();
      const Eigen::Index n = pairs_.n++;
      pairs_.src.col(n) = r;
      pairs_.dst.col(n) = t;
      if (pairs_.nrm.size()) pairs_.nrm.col(n) = (*in_.target_normals)[size_t(j)].cast<double>();
      pairs_.sum2 += d2;
    }
  }
  const IcpInput& in_;
  const IcpOptions& o_;
  Pairs pairs_;
  std::vector<int32_t> nearest_;  ///< the grid's answers of a pass
};

// Minimises sum ((p + w x p + tau - q) . n)^2 over the small rotation w and translation tau.
Pose PointToPlaneStep(const Pairs& P, const Pose& pose) {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
  for (Eigen::Index i = 0; i < P.n; ++i) {
    const Eigen::Vector3d p = pose * Eigen::Vector3d(P.src.col(i));
    const Eigen::Vector3d n = P.nrm.col(i);
    Eigen::Matrix<double, 6, 1> J;
    J << p.cross(n), n;
    A += J * J.transpose();
    b -= J * (p - P.dst.col(i)).dot(n);
  }
  const Eigen::Matrix<double, 6, 1> x = A.ldlt().solve(b);
  if (!x.allFinite()) return pose;
  const Eigen::Vector3d w = x.head<3>();
  Pose inc;
  const double angle = w.norm();
  inc.R = angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                    : Eigen::Matrix3d::Identity();
  inc.t = x.tail<3>();
  return inc * pose;
}

Pose Step(const Pairs& P, const Pose& pose, IcpMetric metric) {
  if (metric == IcpMetric::kPointToPlane) return PointToPlaneStep(P, pose);
  return RigidFit(P.src.leftCols(P.n), P.dst.leftCols(P.n));
}

// Largest displacement `next` causes, relative to `pose`, over the paired points' bounding sphere.
double StepSize(const Pairs& P, const Pose& pose, const Pose& next) {
  const Eigen::Vector3d c = P.src.leftCols(P.n).rowwise().mean();
  const double radius = (P.src.leftCols(P.n).colwise() - c).colwise().norm().maxCoeff();
  const Pose step = next * pose.Inverse();
  const Eigen::Vector3d pc = pose * c;
  return (step * pc - pc).norm() + Eigen::AngleAxisd(step.R).angle() * radius;
}

IcpResult Monotone(Pairer& pairer, const Pose& initial, const IcpOptions& o) {
  const Pairs* P = &pairer.Pass(initial, pairer.RadiusAt(0));
  IcpResult result{initial, P->Fitness(), 0, size_t(P->n)};
  for (int it = 0; it < o.max_iterations; ++it) {
    if (size_t(P->n) < std::max<size_t>(o.min_pairs, 1)) break;
    const Pose candidate = Step(*P, result.pose, o.metric);
    P = &pairer.Pass(candidate, pairer.RadiusAt(it + 1));
    const double f = P->Fitness();
    if (!(f < result.fitness)) break;
    const double gain = (result.fitness - f) / std::max(result.fitness, 1e-300);
    result = {candidate, f, it + 1, size_t(P->n)};
    if (gain < o.min_improvement) break;
  }
  return result;
}

IcpResult Stepping(Pairer& pairer, const Pose& initial, const IcpOptions& o) {
  IcpResult result{initial, kInf, 0, 0};
  for (int it = 0; it < o.max_iterations; ++it) {
    const Pairs& P = pairer.Pass(result.pose, pairer.RadiusAt(it));
    result.fitness = P.Fitness();
    result.pairs = size_t(P.n);
    if (size_t(P.n) < std::max<size_t>(o.min_pairs, 1)) break;
    const Pose next = Step(P, result.pose, o.metric);
    const double moved = o.min_step > 0 ? StepSize(P, result.pose, next) : kInf;
    result.pose = next;
    result.iterations = it + 1;
    const double f = o.max_iterations > 1 ? double(it) / double(o.max_iterations - 1) : 1.0;
    if (moved < o.min_step && f > 0.5) break;
  }
  return result;
}

}  // namespace

Pose RigidFit(const Eigen::Ref<const Eigen::Matrix3Xd>& src,
              const Eigen::Ref<const Eigen::Matrix3Xd>& dst) {
  const Eigen::Index n = src.cols();
  if (n == 0 || dst.cols() != n) return Pose();
  Eigen::Vector3d ms = Eigen::Vector3d::Zero(), md = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) ms += src.col(i), md += dst.col(i);
  ms /= double(n);
  md /= double(n);
  // The cross-covariance of the centred pairs, accumulated in place (no centred copies and no
  // general matrix product: the step of a short ICP run was mostly that overhead).
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d a = dst.col(i) - md, b = src.col(i) - ms;
    sigma.noalias() += a * b.transpose();
  }
  sigma /= double(n);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(2) = -1;
  Pose pose;
  pose.R = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  pose.t = md - pose.R * ms;
  return pose;
}

IcpResult Icp(const IcpInput& input, const Pose& initial, const IcpOptions& options) {
  const bool plane = options.metric == IcpMetric::kPointToPlane;
  const bool to_model = options.pairing == Pairing::kTargetToModel;
  if (!options.grid && !input.search)
    throw std::invalid_argument("Icp: no search and no grid for the pairs");
  if (plane && !(to_model ? input.model_normals : input.target_normals))
    throw std::invalid_argument("Icp: point-to-plane needs the searched cloud's normals");
  Pairer pairer(input, options);
  if (input.model.size() < 3 || input.target.size() < 3) {
    const Pairs& P = pairer.Pass(initial, pairer.RadiusAt(0));
    return {initial, P.Fitness(), 0, size_t(P.n)};
  }
  return options.monotone ? Monotone(pairer, initial, options) : Stepping(pairer, initial, options);
}

}  // namespace evorec::geometry
