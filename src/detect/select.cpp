// Stage "select": greedy cross-model selection (the hypothesis explaining the most scene
// points well goes first; one sharing most of its points with an accepted one is explained
// away), the final fine ICP of each winner, explain-away, and the final selection over rounds.
#include <algorithm>

#include "detect/stages.h"

namespace evorec::detect::stages {
namespace {

double Quality(const Hypothesis& h) {
  return double(h.evidence.explained.size()) * h.evidence.score;
}
bool BetterExplains(const Hypothesis& a, const Hypothesis& b) { return Quality(a) > Quality(b); }

bool Conflicts(const Hypothesis& h, const std::vector<Hypothesis>& accepted, double max_overlap) {
  for (const Hypothesis& a : accepted) {
    const size_t shared = Overlap(h.evidence.explained, a.evidence.explained);
    const size_t smaller = std::min(h.evidence.explained.size(), a.evidence.explained.size());
    if (smaller == 0 || double(shared) > max_overlap * double(smaller)) return true;
  }
  return false;
}

size_t MaxInstances(const SelectOptions& o) {
  return o.max_instances > 0 ? size_t(o.max_instances) : SIZE_MAX;
}

}  // namespace

void FineFit(Hypothesis& h, const Slot& slot, const WorkingScene& ws) {
  const IcpSchedule fine{ws.tau, 0.4 * ws.tau, 30};
  const Pose refined =
      FitIcp(slot.verify, h.pose, ws.objects.points, *ws.nearest, fine, ws.viewpoint);
  Evidence e = Verify(slot.verify, refined, ws.ctx, &slot.search);
  if (e.score >= h.evidence.score) h.pose = refined, h.evidence = std::move(e);
}

size_t SelectRound(int round, std::vector<Hypothesis> round_h, const std::vector<Slot>& slots,
                   const WorkingScene& ws, const DetectOptions& o, std::vector<bool>& taken,
                   std::vector<Hypothesis>& accepted, std::vector<Hypothesis>& rejected,
                   std::vector<Hypothesis>& pool) {
  const size_t max_instances = MaxInstances(o.select);
  std::stable_sort(round_h.begin(), round_h.end(), BetterExplains);
  size_t fresh = 0;
  std::vector<int> near;
  for (Hypothesis& h : round_h) {
    if (!h.passes || accepted.size() >= max_instances ||
        Conflicts(h, accepted, o.select.max_overlap)) {
      if (h.why.empty()) h.why = accepted.size() >= max_instances ? "limit" : "conflict";
      rejected.push_back(std::move(h));
      continue;
    }
    const Slot& slot = slots[size_t(h.slot)];
    if (o.refine.icp) FineFit(h, slot, ws);
    // Explain away: every scene point near the posed model is taken.
    for (const Point& p : slot.verify.points) {
      ws.grid->Radius(h.pose * p.cast<double>(), 1.5 * ws.tau, near);
      for (int j : near) taken[size_t(j)] = true;
    }
    accepted.push_back(h);
    pool.push_back(std::move(h));
    ++fresh;
  }
  // A later round may find what an earlier one explained with the wrong model (a small box
  // on a corner of a big object): rejected hypotheses that pass compete in the final pass.
  for (const Hypothesis& h : rejected)
    if (h.passes && h.round == round) pool.push_back(h);
  return fresh;
}

std::vector<Hypothesis> FinalSelect(std::vector<Hypothesis> pool, const SelectOptions& o,
                                    std::vector<Hypothesis>& lost) {
  const size_t max_instances = MaxInstances(o);
  std::stable_sort(pool.begin(), pool.end(), BetterExplains);
  std::vector<Hypothesis> accepted;
  for (const Hypothesis& h : pool) {
    if (accepted.size() < max_instances && !Conflicts(h, accepted, o.max_overlap))
      accepted.push_back(h);
    else if (h.why.empty())  // accepted in its round (the others are in `rejected` already)
      lost.push_back(h),
          lost.back().why = accepted.size() >= max_instances ? "limit" : "final-conflict";
  }
  return accepted;
}

Detection ToDetection(const Hypothesis& h, const std::vector<Slot>& slots,
                      const io::ModelDatabase& db, const WorkingScene& ws) {
  const Slot& slot = slots[size_t(h.slot)];
  Detection d;
  d.model_index = slot.model;
  d.model = db.models[size_t(slot.model)].name;
  // p_scene = R (p - c) + t' + offset = R p + (t' - R c + offset).
  d.pose.R = h.pose.R;
  d.pose.t = h.pose.t - h.pose.R * slot.centroid + ws.offset;
  d.score = h.evidence.score;
  d.fitness = h.evidence.fitness;
  d.inlier_fraction = h.evidence.inlier_fraction;
  d.rmse = h.evidence.rmse;
  d.inliers = h.evidence.inliers;
  d.free_space = h.evidence.free_space;
  d.clutter_fraction = h.evidence.clutter_fraction;
  for (int j : h.evidence.explained) d.scene_points.push_back(ws.full_index[size_t(j)]);
  d.round = h.round;
  d.rejected = h.why;
  return d;
}

}  // namespace evorec::detect::stages
