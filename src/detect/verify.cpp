// Stage "verify": the evidence for a posed model and the acceptance thresholds. The expected
// set is "visible minus occluded minus unobserved": points hidden behind other observed surface
// say nothing either way, so mutual occlusion does not lower a correct hypothesis' score, and
// neither do steep faces whose returns the sensor lost.
#include "detect/verify.h"

#include <time.h>

#include <algorithm>
#include <cmath>

#include "detect/stages.h"
#include "detect/verify_detail.h"

namespace evorec::detect {
namespace {

using detail::Marks;
thread_local Marks explained_marks, shell_marks, support_marks;
thread_local detail::Owner owners;

// The clutter term: unexplained scene points near the posed shell model (see VerifyContext).
double Clutter(const Pose& pose, const VerifyContext& ctx, const Cloud* shell_model,
               const Marks& explained, const Evidence& e) {
  // Aldoma et al.'s clutter term: a hypothesis that sits inside a larger surface leaves that
  // surface's points around it unexplained. Points of a separate (unconnected) object nearby
  // are not this hypothesis' clutter.
  const std::vector<int> mine = detail::ExplainedComponents(ctx, e);
  // A touching neighbour is not a misfit: with smooth-surface segments, an unexplained point
  // weighs the share of the hypothesis' own explained points that lie on its segment. A box
  // posed on a face of a larger box explains mostly that face, whose rest then counts in
  // full; a neighbour's surface, of which the hypothesis explains a contact strip, barely.
  std::vector<std::pair<int, double>> share;  // (segment, explained share), by segment
  if (ctx.segments) {
    std::vector<int> segs;
    for (int j : e.explained) segs.push_back((*ctx.segments)[size_t(j)]);
    std::sort(segs.begin(), segs.end());
    for (size_t a = 0, b = 0; a < segs.size(); a = b) {
      while (b < segs.size() && segs[b] == segs[a]) ++b;
      share.emplace_back(segs[a], double(b - a) / double(segs.size()));
    }
  }
  auto weight = [&](int k) {
    if (!ctx.segments) return 1.0;
    const int s = (*ctx.segments)[size_t(k)];
    const auto it = std::lower_bound(share.begin(), share.end(), std::make_pair(s, -1.0));
    return it != share.end() && it->first == s ? it->second : 0.0;
  };
  Marks& shell = shell_marks;
  shell.Begin(ctx.scene->size());
  double clutter = 0;
  // The tangent-plane continuation rule (VerifyContext::normals with continuation_radius 0).
  const bool continuation = ctx.normals && shell_model->has_normals();
  const bool support = continuation && ctx.support && ctx.support_points;
  if (support) support_marks.Begin(ctx.support_points->size());
  for (size_t i = 0; i < shell_model->size(); ++i) {
    const Eigen::Vector3d q = pose * shell_model->points[i].cast<double>();
    Eigen::Vector3d anchor, n;
    bool edge_on = false;  // the surface this shell point explains is itself seen edge-on
    if (continuation) {
      // The scene surface that this visible shell point explains (its nearest scene point):
      // clutter is what continues its tangent plane past the model's outline.
      const Eigen::Vector3d normal = pose.R * shell_model->normals[i].cast<double>();
      if (normal.dot(ctx.viewpoint - q) <= 0) continue;
      const int j = ctx.grid->Nearest(q, ctx.tau);
      if (j < 0) continue;
      anchor = (*ctx.scene)[size_t(j)].cast<double>();
      n = (*ctx.normals)[size_t(j)].cast<double>();
      edge_on = n.dot((ctx.viewpoint - anchor).normalized()) < ctx.veil_cos;
      if (support) clutter += detail::SupportClutter(q, normal, ctx, support_marks);
    }
    ctx.grid->ForEachWithin(q, ctx.clutter_radius, [&](int k, double) {
      if (explained.Has(k) || shell.Has(k)) return;
      if (continuation) {
        // Not marked when it fails here: another shell point may be the one it continues.
        // A point seen edge-on is a flying pixel or a veil only beside a surface seen properly.
        const Eigen::Vector3d nk = (*ctx.normals)[size_t(k)].cast<double>();
        const Eigen::Vector3d pk = (*ctx.scene)[size_t(k)].cast<double>();
        if (!edge_on && nk.dot((ctx.viewpoint - pk).normalized()) < ctx.veil_cos) return;
        if (nk.dot(n) < ctx.continuation_cos || std::abs(n.dot(pk - anchor)) > ctx.continuation_tol)
          return;
      }
      shell.Insert(k);
      if (ctx.labels && !std::binary_search(mine.begin(), mine.end(), (*ctx.labels)[size_t(k)]))
        return;
      clutter += weight(k);
    });
  }
  return clutter;
}

int64_t ThreadCpuNs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return int64_t(ts.tv_sec) * 1000000000 + int64_t(ts.tv_nsec);
}

Evidence Evaluate(const Cloud& model, const Pose& pose, const VerifyContext& ctx,
                  const Cloud* shell_model) {
  Evidence e;
  const double tau2 = ctx.tau * ctx.tau;
  const bool normals = model.has_normals();
  double sum_in2 = 0.0, sum_rho = 0.0, sum_w = 0.0;
  Marks& explained = explained_marks;
  explained.Begin(ctx.scene->size());
  // The continuation rule's seeds need the model point nearest each explained scene point.
  const bool continuation = normals && ctx.normals && ctx.continuation_radius > 0 && shell_model &&
                            shell_model->has_normals();
  detail::Owner& owner = owners;
  if (continuation) owner.Resize(ctx.scene->size());
  e.points = model.size();
  for (size_t i = 0; i < model.size(); ++i) {
    const Eigen::Vector3d q = pose * model.points[i].cast<double>();
    // Every scene point on the posed surface is explained, seen at a grazing angle or not; the
    // nearest of them (the last of equally near ones, as GridIndex::Nearest) is the inlier.
    double d2 = tau2;
    int j = -1;
    ctx.grid->ForEachWithin(q, ctx.tau, [&](int k, double d) {
      if (explained.Insert(k)) {
        e.explained.push_back(k);
        if (continuation) owner.index[size_t(k)] = int(i), owner.d2[size_t(k)] = d;
      } else if (continuation && d < owner.d2[size_t(k)]) {
        owner.index[size_t(k)] = int(i), owner.d2[size_t(k)] = d;
      }
      if (d <= d2) d2 = d, j = k;
    });
    bool steep = false;
    if (normals) {
      const Eigen::Vector3d n = pose.R * model.normals[i].cast<double>();
      const Eigen::Vector3d ray = ctx.viewpoint - q;
      const double facing = n.dot(ray), range = ray.norm();
      if (facing <= ctx.min_facing * range) continue;
      steep = facing < ctx.unobserved_cos * range;
    }
    ++e.visible;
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
      if (s == RayState::kUnknown && steep) {
        ++e.unobserved;
        continue;
      }
      if (s == RayState::kFreeSpace) ++e.free_space;
    }
    sum_rho += tau2;
  }
  std::sort(e.explained.begin(), e.explained.end());
  if (shell_model && ctx.clutter_radius > 0) {
    e.clutter = continuation ? detail::ContinuationClutter(model, pose, ctx, *shell_model,
                                                           explained, owner, e)
                             : Clutter(pose, ctx, shell_model, explained, e);
    e.clutter_fraction = double(e.clutter) / double(std::max<size_t>(1, e.explained.size()));
  }
  const size_t expected = e.visible - e.occluded - e.unobserved;
  if (expected == 0) {
    e.fitness = tau2;
    return e;
  }
  e.fitness = sum_rho / double(expected);
  e.rmse = e.inliers ? std::sqrt(sum_in2 / double(e.inliers)) : 0.0;
  e.inlier_fraction = double(e.inliers) / double(expected);
  e.score = std::clamp(
      (sum_w - double(e.free_space)) / double(expected) - ctx.clutter_weight * e.clutter_fraction,
      0.0, 1.0);
  return e;
}

}  // namespace

Evidence Verify(const Cloud& model, const Pose& pose, const VerifyContext& ctx,
                const Cloud* shell_model) {
  if (!ctx.cpu_ns) return Evaluate(model, pose, ctx, shell_model);
  const int64_t t0 = ThreadCpuNs();
  Evidence e = Evaluate(model, pose, ctx, shell_model);
  ctx.cpu_ns->fetch_add(ThreadCpuNs() - t0, std::memory_order_relaxed);
  return e;
}

size_t Overlap(const std::vector<int>& a, const std::vector<int>& b) {
  size_t n = 0;
  for (size_t i = 0, j = 0; i < a.size() && j < b.size();) {
    if (a[i] < b[j])
      ++i;
    else if (b[j] < a[i])
      ++j;
    else
      ++n, ++i, ++j;
  }
  return n;
}

}  // namespace evorec::detect

namespace evorec::detect::stages {

void Judge(Hypothesis& h, const VerifyOptions& o) {
  const Evidence& e = h.evidence;
  const size_t expected = e.visible - e.occluded - e.unobserved;
  h.passes = e.score >= o.min_score && e.inlier_fraction >= o.min_inlier_fraction &&
             e.clutter_fraction <= o.max_clutter_fraction && e.inliers >= o.min_inliers &&
             double(expected) >= o.min_expected_fraction * double(e.visible);
  if (!h.passes) h.why = "thresholds";
}

}  // namespace evorec::detect::stages
