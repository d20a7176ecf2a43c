// Stage "compete" (CompeteOptions, opt-in): after the explain-away rounds, the region of each
// accepted detection is proposed again with every model, its own included: swarms seeded
// where a model's centroid can lie if the detection's points are on its surface, and the
// generator (when set) on the scene around it. The proposals are refined, verified and fitted
// like any round's, and the passing ones join the final selection, which keeps whichever
// explains more. Without it a small box accepted on part of a missed larger object, or an
// ewer at a wrong turn, has no rival: its points are taken, so later rounds propose around it.
#include <algorithm>

#include "core/interrupt.h"
#include "detect/stages.h"

namespace evorec::detect::stages {
namespace {

Bounds ExplainedBounds(const Hypothesis& h, const WorkingScene& ws) {
  Bounds b;
  if (h.evidence.explained.empty()) {
    b.min = b.max = h.pose.t;
    return b;
  }
  b.min = b.max = ws.objects.points[size_t(h.evidence.explained[0])].cast<double>();
  for (int i : h.evidence.explained) {
    const Eigen::Vector3d p = ws.objects.points[size_t(i)].cast<double>();
    b.min = b.min.cwiseMin(p), b.max = b.max.cwiseMax(p);
  }
  return b;
}

// The object points within `reach` of the hypothesis' centre (one linear pass: a radius of
// several model sizes covers too many grid cells for the index to help).
std::vector<Point> Region(const Hypothesis& h, double reach, const WorkingScene& ws) {
  std::vector<Point> out;
  const double r2 = reach * reach;
  for (const Point& p : ws.objects.points)
    if ((p.cast<double>() - h.pose.t).squaredNorm() <= r2) out.push_back(p);
  return out;
}

// The swarms' and the generator's proposals for every winner's region, best first per source.
bool RegionProposals(const Round& round, const std::vector<Hypothesis>& winners,
                     const std::vector<Slot>& slots, const WorkingScene& ws, Run& run,
                     std::vector<Proposal>& out) {
  const DetectOptions& o = run.o;
  const CompeteOptions& co = o.compete;
  const bool replaced = o.propose.generator && o.propose.generator_mode == GeneratorMode::kReplace;
  if (co.swarms > 0 && !replaced) {
    std::vector<optim::Box> boxes;
    std::vector<int> box_slot;
    for (const Hypothesis& w : winners) {
      const Bounds b = ExplainedBounds(w, ws);
      for (size_t k = 0; k < slots.size(); ++k)
        for (int r = 0; r < co.swarms; ++r)
          boxes.push_back(CentroidBox(b, slots[k])), box_slot.push_back(int(k));
    }
    RunSwarms(round, slots, ws, run, boxes, box_slot, out);
    if (run.res.status == optim::Status::kInterrupted) return false;
  }
  if (!o.propose.generator || !co.generator) return true;
  double largest = 0.0;
  for (const Slot& s : slots) largest = std::max(largest, s.radius);
  for (const Hypothesis& w : winners) {
    if (run.OverBudget()) break;
    const double reach = slots[size_t(w.slot)].radius + co.generator_reach * largest;
    const std::vector<Point> region = Region(w, reach, ws);
    if (!RegionGeneratorProposals(round, region, slots, ws, run, out)) return false;
  }
  return true;
}

}  // namespace

size_t Compete(const std::vector<Hypothesis>& winners, const std::vector<Slot>& slots,
               const WorkingScene& ws, Run& run, std::vector<Hypothesis>& pool,
               std::vector<Hypothesis>& rejected) {
  const DetectOptions& o = run.o;
  if (winners.empty() || run.OverBudget() || Interrupted()) return 0;
  const double cpu0 = CpuMs();
  Round round;
  // An index of its own: the swarms' seed differs from every round's, and the detections it
  // contributes report it as their round.
  round.index = o.select.max_rounds;
  round.left_ms = o.time_budget_ms > 0 ? o.time_budget_ms - MsSince(run.t0) : 0.0;
  // The whole scene is the target: a rival must be free to explain the winner's points.
  round.rest.points = ws.objects.points;
  for (const Hypothesis& w : winners) round.clusters.push_back(w.evidence.explained);
  round.started = Clock::now();
  run.backend.SetTarget(round.rest);
  std::vector<Proposal> proposals;
  const int rounds = run.res.rounds;  // the stages below count rounds; this is none
  const bool proposed = RegionProposals(round, winners, slots, ws, run, proposals);
  run.res.rounds = rounds;
  if (!proposed || proposals.empty()) {
    run.res.timing.compete_cpu += CpuMs() - cpu0;
    return 0;
  }
  std::vector<Hypothesis> refined = Refine(round, proposals, slots, ws, run, rejected);
  size_t joined = 0;
  for (Hypothesis& h : refined) {
    Judge(h, o.verify);
    if (!h.passes) {
      rejected.push_back(std::move(h));
      continue;
    }
    if (o.refine.icp) FineFit(h, slots[size_t(h.slot)], ws);
    pool.push_back(std::move(h));
    ++joined;
  }
  run.res.timing.compete_cpu += CpuMs() - cpu0;
  return joined;
}

}  // namespace evorec::detect::stages
