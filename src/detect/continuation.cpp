// The clutter term's continuation rule: what counts as clutter is the scene surface that runs
// on smoothly, along its own curvature, from the surface the posed model explains as its own.
// A touching neighbour meets that surface at a crease or a depth step and does not count; the
// rest of a face, a horse's body or a mallet's head around a small model posed on it does.
#include <cmath>

#include "detect/verify_detail.h"

namespace evorec::detect::detail {
namespace {

thread_local Marks candidate_marks, visited_marks, support_marks;

// Normal estimates scatter by several degrees on a smooth surface (12 neighbours, sensor
// noise): a step may turn this much beyond what the surface's curvature allows.
const double kNormalNoise = 15.0 * M_PI / 180.0;

bool EdgeOn(const VerifyContext& ctx, int k) {
  const Eigen::Vector3d p = (*ctx.scene)[size_t(k)].cast<double>();
  return (*ctx.normals)[size_t(k)].cast<double>().dot((ctx.viewpoint - p).normalized()) <
         ctx.veil_cos;
}

// One step (either way) along a smooth scene surface between points a and b, d2 apart: the
// normals turn no more than a surface curved with radius continuation_radius turns over the
// distance (plus the estimates' noise), and b lies on the arc through a (within
// continuation_step_tol along the mean normal: not behind a depth step, however shallow). A crease
// (a neighbour standing on or leaning against the surface) turns the normals over the width of the
// normal estimates, far faster. Points seen edge-on join only points seen edge-on: beside a surface
// seen properly they are flying pixels or a veil, while a surface seen edge-on (a far floor)
// continues like any other.
bool SmoothStep(const VerifyContext& ctx, int a, int b, double d2) {
  const Eigen::Vector3d na = (*ctx.normals)[size_t(a)].cast<double>();
  const Eigen::Vector3d nb = (*ctx.normals)[size_t(b)].cast<double>();
  const double turn = std::acos(std::clamp(na.dot(nb), -1.0, 1.0));
  if (turn > kNormalNoise + std::sqrt(d2) / ctx.continuation_radius) return false;
  const Eigen::Vector3d d = ((*ctx.scene)[size_t(b)] - (*ctx.scene)[size_t(a)]).cast<double>();
  if (std::abs(0.5 * (na + nb).dot(d)) > ctx.continuation_step_tol) return false;
  return EdgeOn(ctx, a) == EdgeOn(ctx, b);
}

// The candidates (unexplained points near the shell model) that smooth steps join to a seed:
// an explained point whose normal is within acos(continuation_cos) of the posed model's
// nearest point's, the surface the model explains as its own. Paths run over the candidates
// and the other explained points (a small box sunk into a larger object explains that
// object's surface around its sides too, at normals of its own), one connected piece at a
// time, so the seeds inside the model's outline are never expanded.
double AttachedCandidates(const Cloud& model, const Pose& pose, const VerifyContext& ctx,
                          const std::vector<int>& candidates, const Marks& candidate,
                          const Marks& explained, const Owner& owner,
                          const std::vector<int>& mine) {
  // A scene point seen edge-on seeds only where the model's surface is seen edge-on too:
  // beside a surface seen properly it is a veil, however well its normal agrees.
  auto seed = [&](int j) {
    const Eigen::Vector3d nm =
        pose.R * model.normals[size_t(owner.index[size_t(j)])].cast<double>();
    if ((*ctx.normals)[size_t(j)].cast<double>().dot(nm) < ctx.continuation_cos) return false;
    const Eigen::Vector3d p = (*ctx.scene)[size_t(j)].cast<double>();
    return !EdgeOn(ctx, j) || nm.dot((ctx.viewpoint - p).normalized()) < ctx.veil_cos;
  };
  Marks& visited = visited_marks;
  visited.Begin(ctx.scene->size());
  thread_local std::vector<int> piece;
  double clutter = 0;
  for (int c : candidates) {
    if (!visited.Insert(c)) continue;
    piece.assign(1, c);
    bool attached = false;
    for (size_t h = 0; h < piece.size(); ++h) {
      const int a = piece[h];
      ctx.grid->ForEachWithin((*ctx.scene)[size_t(a)].cast<double>(), ctx.continuation_step,
                              [&](int k, double d2) {
                                const bool cand = candidate.Has(k);
                                if (visited.Has(k) || (!cand && !explained.Has(k))) return;
                                if (!SmoothStep(ctx, a, k, d2)) return;
                                if (!cand && seed(k)) {
                                  attached = true;  // seeds end a path, they are not expanded
                                  return;
                                }
                                visited.Insert(k);
                                piece.push_back(k);
                              });
    }
    if (!attached) continue;
    for (int k : piece)
      if (candidate.Has(k) &&
          (!ctx.labels || std::binary_search(mine.begin(), mine.end(), (*ctx.labels)[size_t(k)])))
        clutter += 1;
  }
  return clutter;
}

}  // namespace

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

std::vector<int> ExplainedComponents(const VerifyContext& ctx, const Evidence& e) {
  std::vector<int> mine;
  if (!ctx.labels) return mine;
  for (int j : e.explained) mine.push_back((*ctx.labels)[size_t(j)]);
  std::sort(mine.begin(), mine.end());
  mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
  return mine;
}

double ContinuationClutter(const Cloud& model, const Pose& pose, const VerifyContext& ctx,
                           const Cloud& shell_model, const Marks& explained, const Owner& owner,
                           const Evidence& e) {
  Marks& candidate = candidate_marks;
  candidate.Begin(ctx.scene->size());
  thread_local std::vector<int> candidates;
  candidates.clear();
  const bool support = ctx.support && ctx.support_points;
  if (support) support_marks.Begin(ctx.support_points->size());
  double clutter = 0;
  for (size_t i = 0; i < shell_model.size(); ++i) {
    const Eigen::Vector3d q = pose * shell_model.points[i].cast<double>();
    if (support) {
      // The removed support plane continues a visible shell point's surface that explains
      // scene points and lies in the plane.
      const Eigen::Vector3d normal = pose.R * shell_model.normals[i].cast<double>();
      if (normal.dot(ctx.viewpoint - q) > 0 && ctx.grid->Nearest(q, ctx.tau) >= 0)
        clutter += SupportClutter(q, normal, ctx, support_marks);
    }
    ctx.grid->ForEachWithin(q, ctx.clutter_radius, [&](int k, double) {
      if (!explained.Has(k) && candidate.Insert(k)) candidates.push_back(k);
    });
  }
  return clutter + AttachedCandidates(model, pose, ctx, candidates, candidate, explained, owner,
                                      ExplainedComponents(ctx, e));
}

}  // namespace evorec::detect::detail
