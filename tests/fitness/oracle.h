// Test-only double-precision oracle for the fitness functions and random test data. It shares no
// code with src/fitness or kernels_cl (deliberately written out again, in double).
#pragma once
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "core/cloud.h"
#include "fitness/backend.h"

namespace evorec::fitness::test {

struct Rigid {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

/// The pose exactly as the backend sees it (float R, t), widened to double.
inline Rigid FromQuery(const PoseQuery& q) {
  Rigid m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.R(r, c) = q.R[3 * r + c];
    m.t[r] = q.t[r];
  }
  return m;
}

inline PoseQuery ToQuery(const Rigid& m, int reference) {
  PoseQuery q;
  q.reference = reference;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) q.R[3 * r + c] = static_cast<float>(m.R(r, c));
    q.t[r] = static_cast<float>(m.t[r]);
  }
  return q;
}

inline Rigid RandomRigid(std::mt19937& rng, double max_angle, double max_shift) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::Vector3d axis(n(rng), n(rng), n(rng));
  axis.normalize();
  Rigid m;
  m.R = Eigen::AngleAxisd(max_angle * u(rng), axis).toRotationMatrix();
  Eigen::Vector3d dir(n(rng), n(rng), n(rng));
  m.t = dir.normalized() * (max_shift * u(rng));
  return m;
}

inline Rigid Compose(const Rigid& a, const Rigid& b) {  // a ∘ b
  return {a.R * b.R, a.R * b.t + a.t};
}

/// A bumpy closed surface (radius ~size/2) with outward normals and some noise: object-like.
inline Cloud RandomObject(std::mt19937& rng, int n, double size) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0.6, 1.4);
  Eigen::Vector3d axes(u(rng), u(rng), u(rng));
  double bump = 0.1 * u(rng), freq = 2 + 3 * u(rng);
  Cloud c;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d d(g(rng), g(rng), g(rng));
    d.normalize();
    double r = 0.5 * size * (1 + bump * std::sin(freq * d.x()) * std::cos(freq * d.y()));
    Eigen::Vector3d p = r * axes.cwiseProduct(d);
    Eigen::Vector3d nrm = axes.cwiseInverse().cwiseProduct(d).normalized();
    c.points.push_back(p.cast<float>());
    c.normals.push_back(nrm.cast<float>());
  }
  return c;
}

inline Cloud Transform(const Cloud& c, const Rigid& m) {
  Cloud out;
  for (size_t i = 0; i < c.size(); ++i) {
    out.points.push_back((m.R * c.points[i].cast<double>() + m.t).cast<float>());
    if (c.has_normals()) out.normals.push_back((m.R * c.normals[i].cast<double>()).cast<float>());
  }
  return out;
}

inline double NearestD2(const Eigen::Vector3d& x, const std::vector<Eigen::Vector3d>& cloud) {
  double best = INFINITY;
  for (const auto& p : cloud) best = std::min(best, (x - p).squaredNorm());
  return best;
}

inline std::vector<Eigen::Vector3d> Widen(const Cloud& c) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : c.points) out.push_back(p.cast<double>());
  return out;
}

/// Target-centric: mean over target points of the squared distance to the posed reference.
inline double TargetCentric(const Cloud& reference, const Cloud& target, const PoseQuery& q) {
  Rigid m = FromQuery(q);
  std::vector<Eigen::Vector3d> posed;
  for (const auto& p : reference.points) posed.push_back(m.R * p.cast<double>() + m.t);
  double sum = 0;
  for (const auto& p : target.points) sum += NearestD2(p.cast<double>(), posed);
  return sum / target.size();
}

/// Reference-centric oracle; `ambiguous` is set when a point sits on a visibility or inlier edge
/// (float and double may then disagree legitimately).
struct RefResult {
  double fitness = 0;
  uint32_t inliers = 0;
  uint32_t visible = 0;
  bool ambiguous = false;
};
inline RefResult ReferenceCentric(const Cloud& reference, const Cloud& scene, const PoseQuery& q,
                                  const ReferenceCentricOptions& o) {
  Rigid m = FromQuery(q);
  std::vector<Eigen::Vector3d> s = Widen(scene);
  Eigen::Vector3d v(o.viewpoint[0], o.viewpoint[1], o.viewpoint[2]);
  double tau2 = static_cast<double>(o.tau) * o.tau;
  RefResult r;
  double sum = 0;
  for (size_t i = 0; i < reference.size(); ++i) {
    Eigen::Vector3d x = m.R * reference.points[i].cast<double>() + m.t;
    if (o.visibility) {
      Eigen::Vector3d n = m.R * reference.normals[i].cast<double>();
      double dot = n.dot(v - x);
      if (std::abs(dot) < 1e-4 * (v - x).norm()) r.ambiguous = true;
      if (dot <= 0) continue;
    }
    double d2 = NearestD2(x, s);
    if (std::abs(d2 - tau2) < 1e-4 * tau2) r.ambiguous = true;
    sum += std::min(d2, tau2);
    r.inliers += d2 <= tau2;
    ++r.visible;
  }
  r.fitness = r.visible > 0 ? sum / r.visible : tau2;
  return r;
}

/// Per-point bounds on (field - exact) squared distance at x (in the field's frame), for a field
/// with samples on the box [o, o + (dims-1) h] of exact squared distances to `cloud` (inside the box).
/// Let g = d^2, c = the point of the box nearest x, e = |x - c|, I = trilinear interpolation.
/// Field value f = I(c) + e^2.
///  upper: each corner value g(c_i) <= |c_i - p*|^2 (p* nearest to c); with weights w_i summing to 1
///         and sum w_i c_i = c, sum w_i |c_i - p*|^2 = g(c) + sum w_i |c_i - c|^2 <= g(c) + 3h^2/4.
///         Every point lies in the box, so g(x) >= e^2 + g(c) (projection onto a convex set).
///         Hence f - g <= 3h^2/4.
///  lower: d is 1-Lipschitz, |c_i - c| <= sqrt(3) h, so g(c_i) >= g(c) - 2 sqrt(3) h d(c);
///         g(x) <= (e + d(c))^2. Hence f - g >= -2 d(c) (sqrt(3) h + e).
/// Both sides get a float-rounding allowance of 1e-5 (g + h^2).
/// texture (CUDA's hardware trilinear filtering, 8 fractional bits per weight): the value is I at
///  a point c' within dl = sqrt(3) h / 512 of c, so with d(c') <= d(c) + dl and
///  g(c') in [g(c) - 2 d(c) dl, (d(c) + dl)^2] the upper side grows by 2 d(c) dl + dl^2 and the
///  lower side by -(2 d(c) dl + 2 sqrt(3) h dl).
struct Slack {
  double lower = 0, upper = 0, exact = 0;
};
inline Slack FieldSlack(const Eigen::Vector3d& x, const std::vector<Eigen::Vector3d>& cloud,
                        const FieldInfo& f, bool texture = false) {
  Eigen::Vector3d c;
  for (int i = 0; i < 3; ++i) {
    double lo = f.origin[i], hi = f.origin[i] + (f.dims[i] - 1) * static_cast<double>(f.voxel);
    c[i] = std::min(std::max(x[i], lo), hi);
  }
  double h = f.voxel, e = (x - c).norm(), dc = std::sqrt(NearestD2(c, cloud));
  Slack s;
  s.exact = NearestD2(x, cloud);
  double eps = 1e-5 * (s.exact + h * h);
  s.upper = 0.75 * h * h + eps;
  s.lower = -2 * dc * (std::sqrt(3.0) * h + e) - eps;
  if (texture) {
    const double dl = std::sqrt(3.0) * h / 512;
    s.upper += 2 * dc * dl + dl * dl;
    s.lower -= 2 * dc * dl + 2 * std::sqrt(3.0) * h * dl;
  }
  return s;
}

}  // namespace evorec::fitness::test
