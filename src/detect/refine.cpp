// Stage "refine": each proposal pulled in by a coarse ICP, screened with the sparse model,
// verified, and, when well placed, turned about and shifted along its principal axes (all the
// turns of all hypotheses in one batched fitness call), the best turns refined and judged by
// the verification score (optionally also those the sparse model's visible surface ranks best,
// and a further search from a turn that won). Each proposal is refined on its own (on `threads`
// threads) and the results are kept in the proposals' order, so they do not depend on the thread
// count.
#include <algorithm>
#include <cmath>

#include "core/interrupt.h"
#include "core/parallel.h"
#include "detect/stages.h"
#include "geometry/icp.h"
#include "geometry/pose_compare.h"

namespace evorec::detect::stages {
namespace {

struct Item {
  int slot = 0;
  Pose proposed;
  Hypothesis h;
  bool skipped = false, screened = false, spin = false;
  bool repeat = false;                 ///< ICP ended on the pose of an earlier item
  std::vector<Pose> turns;             ///< the turned and shifted poses, then the pose itself
  std::vector<Hypothesis> lost_turns;  ///< DetectOptions::keep_rejected: verified turns that lost
  size_t first_query = 0;              ///< of `turns` in the batched call
};

// The proposals without repeats of a pose already kept.
std::vector<Item> Distinct(const std::vector<Proposal>& proposals, const std::vector<Slot>& slots) {
  std::vector<Item> items;
  for (const Proposal& p : proposals) {
    bool repeat = false;
    for (const Item& seen : items)
      if (seen.slot == p.slot && SamePose(seen.proposed, p.pose, slots[size_t(p.slot)].radius)) {
        repeat = true;
        break;
      }
    if (repeat) continue;
    Item it;
    it.slot = p.slot;
    it.proposed = p.pose;
    items.push_back(std::move(it));
  }
  return items;
}

// Right place, wrong turn (a handle or spout on the far side): the pose turned about each
// principal axis. Right turn, wrong place along an axis (a mallet's head slides along its own
// axis and the thin handle barely moves the fitness): shifts along each principal axis.
void AddTurns(Item& it, const Slot& slot, const RefineOptions& o) {
  const Pose& pose = it.h.pose;
  for (const Eigen::Vector3d& axis : slot.turn_axes)
    for (int step = 1; step <= o.spin_steps; ++step) {
      const double angle = 2.0 * M_PI * step / (o.spin_steps + 1);
      Pose t = pose;
      t.R = pose.R * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      it.turns.push_back(t);
    }
  for (int a = 0; a < 3; ++a)
    for (int step = -o.slide_steps; step <= o.slide_steps; ++step) {
      if (step == 0) continue;
      Pose t = pose;
      t.t = pose.t + pose.R * slot.axes.col(a) * (0.75 * slot.radius * step / o.slide_steps);
      it.turns.push_back(t);
    }
  it.turns.push_back(pose);
}

// The turns that the sparse model's quick verification (visible points only, free space along
// the rays, no clutter probe) ranks best, beyond those in `rank`: the search objective counts
// the model's far side and hidden parts too, so a burner's or a mug's true turn can rank
// low on it while its visible surface fits as well as the pose's.
template <typename Objective>
void AddSeenCandidates(const Item& it, const Slot& slot, const WorkingScene& ws,
                       const RefineOptions& o, const Objective& objective,
                       std::vector<size_t>& rank) {
  std::vector<std::pair<double, size_t>> seen;
  const size_t turns = slot.turn_axes.size() * size_t(o.spin_steps);  // not the shifts
  for (size_t q = 0; q < turns; ++q)
    if (std::find(rank.begin(), rank.end(), q) == rank.end())
      seen.emplace_back(-Verify(slot.search, it.turns[q], ws.quick_ctx).score, q);
  std::stable_sort(seen.begin(), seen.end(), [&](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : objective(a.second) < objective(b.second);
  });
  for (size_t i = 0; i < seen.size() && i < size_t(o.seen_turn_candidates); ++i)
    rank.push_back(seen[i].second);
}

// The search objective only ranks the turns: a handle seen edge-on moves it little, so the
// best few turns are refined and judged by the verification score.
void BestTurn(Item& it, const Slot& slot, const std::vector<float>& fit,
              const std::vector<uint32_t>& inl, const std::vector<Point>& rest,
              const geometry::NeighbourSearch& rest_grid, const IcpSchedule& icp,
              const WorkingScene& ws, const RefineOptions& o, bool keep_lost) {
  Hypothesis& h = it.h;
  const size_t n = it.turns.size();
  const double search_tau2 = ws.search_tau * ws.search_tau;
  auto objective = [&](size_t q) {
    const size_t j = it.first_query + q;
    return double(fit[j]) / search_tau2 - double(inl[j]) / double(slot.search.size());
  };
  // A pose that verification already likes may be a wrong turn whose right one the search
  // objective ranks well below it (it counts a handle hidden behind a neighbour as a miss):
  // then the best turns compete whatever their objective.
  const bool wide = h.evidence.score >= o.wide_spin_score && o.wide_spin_candidates > 0;
  std::vector<size_t> rank;
  for (size_t q = 0; q + 1 < n; ++q)
    if (wide || objective(q) < objective(n - 1) + o.spin_margin) rank.push_back(q);
  std::stable_sort(rank.begin(), rank.end(),
                   [&](size_t a, size_t b) { return objective(a) < objective(b); });
  const int keep = wide ? std::max(o.spin_candidates, o.wide_spin_candidates) : o.spin_candidates;
  if (rank.size() > size_t(keep)) rank.resize(size_t(keep));
  if (o.seen_turn_candidates > 0 && h.evidence.score >= o.seen_turn_score)
    AddSeenCandidates(it, slot, ws, o, objective, rank);
  const Pose start = h.pose;
  std::vector<Pose> tried;  // wide: turns that ICP brought to the same pose are verified once
  for (size_t q : rank) {
    const Pose turned =
        o.icp ? FitIcp(slot.search, it.turns[q], rest, rest_grid, icp, ws.viewpoint) : it.turns[q];
    if (SamePose(turned, start, slot.radius)) continue;
    bool seen = false;
    for (const Pose& p : tried) seen = seen || SamePose(turned, p, slot.radius);
    if (seen) continue;
    if (wide) tried.push_back(turned);
    Evidence e = Verify(slot.verify, turned, ws.ctx, &slot.search);
    const bool better = e.score > h.evidence.score;
    if (keep_lost) {  // the diagnostics see every verified turn: was the truth tried?
      it.lost_turns.push_back(h);
      if (!better) it.lost_turns.back().pose = turned, it.lost_turns.back().evidence = e;
      it.lost_turns.back().why = "turn";
    }
    if (better) h.pose = turned, h.evidence = std::move(e);
  }
  it.turns.clear();
  it.turns.shrink_to_fit();
}

// One turn search of every item marked `spin`: the turns and shifts of all of them in one
// batched fitness call (the backend is not shared between threads; one large batch also suits
// a GPU better than one small call each), then each item's best turns refined and verified.
// An item whose pose moved to a better turn is marked for the next pass; false when none was
// marked for this one.
bool TurnPass(std::vector<Item>& items, const std::vector<Slot>& slots,
              const std::vector<Point>& rest, const geometry::NeighbourSearch& rest_grid,
              const IcpSchedule& icp, const WorkingScene& ws, Run& run) {
  std::vector<fitness::PoseQuery> queries;
  for (Item& it : items) {
    if (!it.spin) continue;
    AddTurns(it, slots[size_t(it.slot)], run.o.refine);
    it.first_query = queries.size();
    const int reference = slots[size_t(it.slot)].reference;
    for (const Pose& t : it.turns) queries.push_back(fitness::QueryFor(reference, t));
  }
  if (queries.empty()) return false;
  std::vector<float> fit;
  std::vector<uint32_t> inl;
  run.backend.EvaluateReferenceCentric(queries, ws.search, fit, inl);
  ParallelFor(items.size(), run.o.threads, [&](size_t i) {
    Item& it = items[i];
    if (!it.spin) return;
    const Pose before = it.h.pose;
    BestTurn(it, slots[size_t(it.slot)], fit, inl, rest, rest_grid, icp, ws, run.o.refine,
             run.o.keep_rejected);
    it.spin = !(before.R == it.h.pose.R && before.t == it.h.pose.t) &&
              it.h.evidence.score >= run.o.refine.seen_turn_score;
  });
  return true;
}

// A near miss (a thin handle, a cylinder that slides along its axis) pulled in with the
// denser model before the thresholds judge it.
void Polish(Hypothesis& h, const Slot& slot, const std::vector<Point>& rest,
            const geometry::NeighbourSearch& rest_grid, const WorkingScene& ws) {
  const IcpSchedule fine{2.0 * ws.tau, 0.4 * ws.tau, 30};
  const Pose refined = FitIcp(slot.verify, h.pose, rest, rest_grid, fine, ws.viewpoint);
  Evidence e = Verify(slot.verify, refined, ws.ctx, &slot.search);
  if (e.score > h.evidence.score) h.pose = refined, h.evidence = std::move(e);
}

}  // namespace

bool SamePose(const Pose& a, const Pose& b, double radius) {
  return geometry::SamePose(a, b, geometry::PoseTolerance{10.0, 0.1 * radius});
}

Pose FitIcp(const Cloud& model, const Pose& init, const std::vector<Point>& target,
            const geometry::NeighbourSearch& search, const IcpSchedule& schedule,
            const Eigen::Vector3d& viewpoint) {
  geometry::IcpOptions o;
  o.pairing = geometry::Pairing::kModelToTarget;
  o.max_iterations = schedule.iterations;
  o.monotone = false;  // the shrinking radius makes the iterations' fitnesses incomparable
  o.min_step = 1e-6;
  o.radius_start = schedule.start;
  o.radius_end = schedule.end;
  o.min_pairs = 6;
  if (model.has_normals()) o.viewpoint = viewpoint;
  const geometry::IcpInput in{model.points, target, &search,
                              model.has_normals() ? &model.normals : nullptr, nullptr};
  return geometry::Icp(in, init, o).pose;
}

std::vector<Hypothesis> Refine(const Round& round, const std::vector<Proposal>& proposals,
                               const std::vector<Slot>& slots, const WorkingScene& ws, Run& run,
                               std::vector<Hypothesis>& screened) {
  const DetectOptions& o = run.o;
  const RefineOptions& ro = o.refine;
  const std::vector<Point>& rest = round.rest.points;
  // Cells of tau: a nearest query scans about (2 r + cell)^3 around q, so cells as small as
  // the final correspondence radius cost far fewer distances than cells of max_dist_start.
  const geometry::GridSearch rest_grid(rest, ws.tau);
  // A coarse pull-in for screening; accepted poses get a fine ICP later.
  const IcpSchedule icp{std::max(2.0 * ws.tau, ws.search_tau), 0.7 * ws.tau, 12};
  std::vector<Item> items = Distinct(proposals, slots);
  // Coarse ICP, the sparse screen, verification, and the turns to try.
  ParallelFor(items.size(), o.threads, [&](size_t i) {
    Item& it = items[i];
    // Best swarms first, so a budget cut still refines the most promising (about one per
    // cluster) hypotheses.
    if ((i >= round.clusters.size() && run.OverBudget()) || Interrupted()) {
      it.skipped = true;
      return;
    }
    const Slot& slot = slots[size_t(it.slot)];
    Hypothesis& h = it.h;
    h.round = round.index;
    h.slot = it.slot;
    h.pose =
        ro.icp ? FitIcp(slot.search, it.proposed, rest, rest_grid, icp, ws.viewpoint) : it.proposed;
    // Most swarms end on clutter: a cheap check with the sparse model screens them out (in a
    // pile the clutter is other objects' surface, which the inliers alone do not tell).
    h.evidence = Verify(slot.search, h.pose, ws.quick_ctx);
    if (h.evidence.inlier_fraction < 0.4 || h.evidence.score < ro.screen_score) {
      h.why = "screen";
      it.screened = true;
      return;
    }
    h.evidence = Verify(slot.verify, h.pose, ws.ctx, &slot.search);
  });
  // A budget cut or an interrupt keeps the refined prefix, as a sequential loop would.
  for (size_t i = 0; i < items.size(); ++i)
    if (items[i].skipped) {
      if (o.time_budget_ms > 0 && !Interrupted()) run.res.status = optim::Status::kTimeout;
      items.resize(i);
      break;
    }
  // Swarms that ICP pulled onto the same pose: the first (best) one is turned, the others
  // would only repeat its turn search.
  for (size_t i = 0; i < items.size(); ++i) {
    Item& it = items[i];
    if (it.screened) continue;
    const Slot& slot = slots[size_t(it.slot)];
    if (ro.dedupe_refined)
      for (size_t j = 0; j < i && !it.repeat; ++j)
        it.repeat = !items[j].screened && !items[j].repeat && items[j].slot == it.slot &&
                    SamePose(items[j].h.pose, it.h.pose, slot.radius);
    it.spin = !it.repeat && ro.spin_steps > 0 && it.h.evidence.inlier_fraction >= 0.5;
  }
  for (int pass = 0; pass < ro.turn_passes; ++pass)
    if (!TurnPass(items, slots, rest, rest_grid, icp, ws, run)) break;
  if (ro.icp && ro.polish)
    ParallelFor(items.size(), o.threads, [&](size_t i) {
      Item& it = items[i];
      const Evidence& e = it.h.evidence;
      if (!it.screened && !it.repeat && e.inlier_fraction >= 0.75 && e.score >= 0.25 &&
          e.score < o.verify.min_score)
        Polish(it.h, slots[size_t(it.slot)], rest, rest_grid, ws);
    });
  std::vector<Hypothesis> refined;
  for (Item& it : items) {
    if (!it.repeat) (it.screened ? screened : refined).push_back(std::move(it.h));
    for (Hypothesis& lost : it.lost_turns) screened.push_back(std::move(lost));
  }
  return refined;
}

}  // namespace evorec::detect::stages
