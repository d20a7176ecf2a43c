// Stage "verify": the evidence for a posed model and the acceptance thresholds. The expected
// set is "visible minus occluded minus unobserved": points hidden behind other observed surface
// say nothing either way, so mutual occlusion does not lower a correct hypothesis' score, and
// neither do steep faces whose returns the sensor lost.
#include "detect/verify.h"

#include <time.h>

#include <algorithm>
#include <cmath>

#include "detect/stages.h"

namespace evorec::detect {
namespace {

// Membership marks over scene indices, one set per thread and reused across calls (an epoch
// stamp instead of clearing): the explained and clutter sets are unions of tens of thousands
// of overlapping radius queries, which sorting and deduplicating cost far more than marking.
struct Marks {
  std::vector<uint32_t> stamp;
  uint32_t epoch = 0;
  void Begin(size_t n) {
    if (stamp.size() < n) stamp.assign(n, 0);
    if (++epoch == 0) std::fill(stamp.begin(), stamp.end(), 0), epoch = 1;
  }
  bool Insert(int i) {
    uint32_t& s = stamp[size_t(i)];
    if (s == epoch) return false;
    s = epoch;
    return true;
  }
  bool Has(int i) const { return stamp[size_t(i)] == epoch; }
};
thread_local Marks explained_marks, shell_marks, support_marks;

// A posed model surface lies in the support plane when it is parallel to it within this angle
// (the false cartons of the Kinect milk scene lie within 20 degrees of the far table; the
// chamfer of a burner's base, meeting the table, at 45) and no farther from it than three
// standard deviations of the support points around it (and continuation_tol): the far table's
// leftovers lie 5-13 mm off a plane whose points there scatter over the whole removal band, a
// burner's base ring 15 mm above a table whose points scatter by 1 mm does not.
const double kInPlaneCos = std::cos(20.0 * M_PI / 180.0);

// The support points within clutter_radius of q, each counted once per hypothesis, where the
// posed model's surface at q (normal nq) lies in the support plane (VerifyContext::support).
double SupportClutter(const Eigen::Vector3d& q, const Eigen::Vector3d& nq, const VerifyContext& ctx,
                      Marks& seen) {
  const double height = std::abs(ctx.support_normal.dot(q) + ctx.support_d);
  if (ctx.support_normal.dot(nq) < kInPlaneCos || height > ctx.continuation_tol) return 0;
  thread_local std::vector<int> near;
  near.clear();
  double sum2 = 0;
  ctx.support->ForEachWithin(q, ctx.clutter_radius, [&](int k, double) {
    const double h =
        ctx.support_normal.dot((*ctx.support_points)[size_t(k)].cast<double>()) + ctx.support_d;
    sum2 += h * h;
    near.push_back(k);
  });
  if (near.empty() || height * height > 9.0 * sum2 / double(near.size())) return 0;
  double clutter = 0;
  for (int k : near)
    if (seen.Insert(k)) clutter += 1;
  return clutter;
}

// The clutter term: unexplained scene points near the posed shell model (see VerifyContext).
double Clutter(const Pose& pose, const VerifyContext& ctx, const Cloud* shell_model,
               const Marks& explained, const Evidence& e) {
  // Aldoma et al.'s clutter term: a hypothesis that sits inside a larger surface leaves that
  // surface's points around it unexplained. Points of a separate (unconnected) object nearby
  // are not this hypothesis' clutter.
  std::vector<int> mine;
  if (ctx.labels) {
    for (int j : e.explained) mine.push_back((*ctx.labels)[size_t(j)]);
    std::sort(mine.begin(), mine.end());
    mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
  }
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
  const bool continuation = ctx.normals && shell_model->has_normals();
  const bool support = continuation && ctx.support && ctx.support_points;
  if (support) support_marks.Begin(ctx.support_points->size());
  for (size_t i = 0; i < shell_model->size(); ++i) {
    const Eigen::Vector3d q = pose * shell_model->points[i].cast<double>();
    Eigen::Vector3d anchor, n;
    bool edge_on = false;  // the surface this shell point explains is itself seen edge-on
    if (continuation) {
      // The scene surface that this visible shell point explains (its nearest scene point):
      // clutter is what continues that surface smoothly past the model's outline.
      const Eigen::Vector3d normal = pose.R * shell_model->normals[i].cast<double>();
      if (normal.dot(ctx.viewpoint - q) <= 0) continue;
      const int j = ctx.grid->Nearest(q, ctx.tau);
      if (j < 0) continue;
      anchor = (*ctx.scene)[size_t(j)].cast<double>();
      n = (*ctx.normals)[size_t(j)].cast<double>();
      edge_on = n.dot((ctx.viewpoint - anchor).normalized()) < ctx.veil_cos;
      if (support) clutter += SupportClutter(q, normal, ctx, support_marks);
    }
    ctx.grid->ForEachWithin(q, ctx.clutter_radius, [&](int k, double) {
      if (explained.Has(k) || shell.Has(k)) return;
      if (continuation) {
        // Not marked when it fails here: another shell point may be the one it continues.
        // A point seen edge-on is a flying pixel or a veil only beside a surface seen properly:
        // where the model explains an edge-on surface (a far floor or wall at grazing
        // incidence), that surface's continuation past the outline is clutter like any other.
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
  e.points = model.size();
  for (size_t i = 0; i < model.size(); ++i) {
    const Eigen::Vector3d q = pose * model.points[i].cast<double>();
    // Every scene point on the posed surface is explained, seen at a grazing angle or not; the
    // nearest of them (the last of equally near ones, as GridIndex::Nearest) is the inlier.
    double d2 = tau2;
    int j = -1;
    ctx.grid->ForEachWithin(q, ctx.tau, [&](int k, double d) {
      if (explained.Insert(k)) e.explained.push_back(k);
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
    e.clutter = Clutter(pose, ctx, shell_model, explained_marks, e);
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
