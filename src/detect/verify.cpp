// The expected set is "visible minus occluded": points hidden behind other observed surface
// say nothing either way, so mutual occlusion does not lower a correct hypothesis' score.
#include "detect/verify.h"

#include <algorithm>
#include <cmath>

namespace evorec::detect {

Evidence Verify(const Cloud& model, const Pose& pose, const VerifyContext& ctx,
                const Cloud* shell_model) {
  Evidence e;
  const double tau2 = ctx.tau * ctx.tau;
  const bool normals = model.has_normals();
  double sum_in2 = 0.0, sum_rho = 0.0, sum_w = 0.0;
  std::vector<int> near;
  e.points = model.size();
  for (size_t i = 0; i < model.size(); ++i) {
    const Eigen::Vector3d q = pose * model.points[i].cast<double>();
    // Every scene point on the posed surface is explained, seen at a grazing angle or not.
    ctx.grid->Radius(q, ctx.tau, near);
    e.explained.insert(e.explained.end(), near.begin(), near.end());
    if (normals) {
      const Eigen::Vector3d n = pose.R * model.normals[i].cast<double>();
      if (n.dot(ctx.viewpoint - q) <= 0) continue;
    }
    ++e.visible;
    double d2 = tau2;
    const int j = ctx.grid->Nearest(q, ctx.tau, &d2);
    if (j >= 0) {
      ++e.inliers;
      sum_in2 += d2;
      sum_rho += d2;
      sum_w += 1.0 - d2 / tau2;
      continue;
    }
    if (ctx.range) {
      const RayState s = ctx.range->Classify(q, ctx.tau);
      if (s == RayState::kOccluded) {
        ++e.occluded;
        continue;
      }
      if (s == RayState::kFreeSpace) ++e.free_space;
    }
    sum_rho += tau2;
  }
  std::sort(e.explained.begin(), e.explained.end());
  e.explained.erase(std::unique(e.explained.begin(), e.explained.end()), e.explained.end());
  if (shell_model && ctx.clutter_radius > 0) {
    // Aldoma et al.'s clutter term: a hypothesis that sits inside a larger surface leaves that
    // surface's points around it unexplained.
    std::vector<int> shell;
    for (const Point& p : shell_model->points) {
      ctx.grid->Radius(pose * p.cast<double>(), ctx.clutter_radius, near);
      shell.insert(shell.end(), near.begin(), near.end());
    }
    std::sort(shell.begin(), shell.end());
    shell.erase(std::unique(shell.begin(), shell.end()), shell.end());
    if (ctx.labels) {
      // Points of a separate (unconnected) object nearby are not this hypothesis' clutter.
      std::vector<int> mine;
      for (int j : e.explained) mine.push_back((*ctx.labels)[size_t(j)]);
      std::sort(mine.begin(), mine.end());
      mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
      shell.erase(std::remove_if(shell.begin(), shell.end(), [&](int j) {
                    return !std::binary_search(mine.begin(), mine.end(), (*ctx.labels)[size_t(j)]);
                  }), shell.end());
    }
    e.clutter = shell.size() - Overlap(shell, e.explained);
    e.clutter_fraction = double(e.clutter) / double(std::max<size_t>(1, e.explained.size()));
  }
  const size_t expected = e.visible - e.occluded;
  if (expected == 0) {
    e.fitness = tau2;
    return e;
  }
  e.fitness = sum_rho / double(expected);
  e.rmse = e.inliers ? std::sqrt(sum_in2 / double(e.inliers)) : 0.0;
  e.inlier_fraction = double(e.inliers) / double(expected);
  e.score = std::clamp((sum_w - double(e.free_space)) / double(expected) -
                           ctx.clutter_weight * e.clutter_fraction, 0.0, 1.0);
  return e;
}

size_t Overlap(const std::vector<int>& a, const std::vector<int>& b) {
  size_t n = 0;
  for (size_t i = 0, j = 0; i < a.size() && j < b.size();) {
    if (a[i] < b[j]) ++i;
    else if (b[j] < a[i]) ++j;
    else ++n, ++i, ++j;
  }
  return n;
}

}  // namespace evorec::detect
