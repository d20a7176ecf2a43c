// The recognizer's refinement stage: the multi-start ICP of every reference, the exact ICP of
// the best ones, and the view check among the near-ties.
#include <algorithm>
#include <limits>

#include "core/interrupt.h"
#include "core/parallel.h"
#include "geometry/pose_compare.h"
#include "optim/encoding.h"
#include "recognize/multistart.h"
#include "recognize/recognizer.h"

namespace evorec::recognize {

// Grid ICP runs of any references on `target`: one batch on the backend's device (RefineOn),
// else the same runs on the host's threads.
std::vector<IcpResult> Recognizer::RunIcps(const std::vector<Point>& target,
                                           const std::vector<fitness::IcpStart>& starts,
                                           const geometry::IcpOptions& o) {
  if (refine_on_backend_) {
    return backend_.RunGridIcp(target, starts,
                               {o.max_iterations, o.min_improvement, int(o.min_pairs)});
  }
  std::vector<IcpResult> out(starts.size());
  ParallelFor(starts.size(), options_.threads, [&](size_t i) {
    const Reference& ref = references_[size_t(starts[i].reference)];
    out[i] = GridIcp(*ref.grid, ref.points, target, starts[i].pose, o);
  });
  return out;
}

// The search's restarts and its best pose turned about the principal axes (and the covering
// starts), so a reference whose body fits with a handle or spout turned away (a basin ICP
// cannot leave) still gets its true pose. Every distinct result per reference, best first (grid
// fitness); centred_pose[r] becomes the best. Each stage runs for all references in one batch:
// the search's pose, the covering screen, the coarse runs, the polish.
std::vector<std::vector<IcpResult>> Recognizer::MultiStart(const Cloud& centred,
                                                           const geometry::NeighbourSearch* seen,
                                                           const optim::RunResult& run,
                                                           const std::vector<Candidate>& cands,
                                                           std::vector<Pose>& centred_pose) {
  const int n_refs = int(references_.size());
  const int swarms = std::max(1, options_.swarms);
  std::vector<std::vector<IcpResult>> alternatives(n_refs);
  MultiStartOptions mo;
  mo.exact = false;
  // Without the view check the three best distinct results, as before it.
  mo.polish = options_.view_margin > 0 ? std::max(1, options_.view_alternatives) : 3;
  auto stopped = [&] { return Interrupted() || deadline_.Passed(); };  // keeps the search's pose
  // Built on first use (after the search, where a signal is polled between references), and
  // handed to the backend once.
  std::vector<char> built(size_t(n_refs), 0);
  ParallelFor(n_refs, options_.threads, [&](int r) {
    Reference& ref = references_[r];
    if (ref.grid) return;
    ref.grid = std::make_shared<const ClosestPointGrid>(ref.points, ref.diameter / 50.0,
                                                        0.15 * ref.diameter);
    built[size_t(r)] = 1;
  });
  for (int r = 0; r < n_refs; ++r)
    if (built[size_t(r)] && refine_on_backend_)
      backend_.SetReferenceGrid(r, references_[r].points, references_[r].grid);
  if (stopped()) return alternatives;
  std::vector<fitness::IcpStart> batch;
  for (int r = 0; r < n_refs; ++r) batch.push_back({r, centred_pose[r]});
  const std::vector<IcpResult> base = RunIcps(centred.points, batch, TargetCentricIcp());
  std::vector<std::vector<Pose>> starts(n_refs);
  for (int r = 0; r < n_refs; ++r) {
    starts[r] = {base[r].pose};
    for (int s = 0; s < swarms; ++s)
      starts[r].push_back(optim::DecodeRigid(run.swarms[size_t(r) * swarms + s].best_x));
    const std::vector<Pose> turned = RotatedStarts(
        base[r].pose, references_[r].axes, Eigen::Vector3d::Zero(), options_.multistart_step_deg);
    starts[r].insert(starts[r].end(), turned.begin(), turned.end());
  }
  if (!covering_.empty() && !stopped()) {
    const std::vector<Point> screen_target = Subsample(centred.points, 200);
    std::vector<std::vector<Pose>> cover(n_refs);
    ParallelFor(n_refs, options_.threads, [&](int r) {
      cover[r] = CoveringStarts(Subsample(references_[r].points, 300), screen_target, covering_);
    });
    batch.clear();
    for (int r = 0; r < n_refs; ++r)
      for (const Pose& p : cover[r]) batch.push_back({r, p});
    const std::vector<IcpResult> screened =
        RunIcps(screen_target, batch, TargetCentricIcp(10, 1e-3));
    for (int r = 0, at = 0; r < n_refs; at += int(cover[r].size()), ++r) {
      const std::vector<IcpResult> mine(screened.begin() + at,
                                        screened.begin() + at + int(cover[r].size()));
      const std::vector<Pose> kept = BestDistinct(mine, options_.covering_keep);
      starts[r].insert(starts[r].end(), kept.begin(), kept.end());
    }
  }
  if (stopped()) return alternatives;
  batch.clear();
  for (int r = 0; r < n_refs; ++r)
    for (const Pose& p : starts[r]) batch.push_back({r, p});
  const std::vector<IcpResult> coarse =
      RunIcps(CoarseTarget(centred.points, mo.coarse_points), batch, mo.coarse);
  std::vector<std::vector<Pose>> picked(n_refs);
  ParallelFor(n_refs, options_.threads, [&](int r) {
    size_t at = 0;
    for (int q = 0; q < r; ++q) at += starts[q].size();
    const std::vector<IcpResult> mine(coarse.begin() + long(at),
                                      coarse.begin() + long(at + starts[r].size()));
    MultiStartOptions ro = mo;
    const Reference& ref = references_[r];
    if (seen) {
      const double tau = ViewTolerance(ref.diameter, cands[r].fitness);
      ro.view = [&, tau](const Pose& p) {
        return UnexplainedFraction(*seen, centred.points, ref.view_points, p, tau);
      };
      ro.view_margin = 1.5 * options_.view_margin;
    }
    picked[r] = PickPolished(mine, ro);
  });
  if (stopped()) return alternatives;
  batch.clear();
  for (int r = 0; r < n_refs; ++r)
    for (const Pose& p : picked[r]) batch.push_back({r, p});
  // Grid pairs rank the polished poses (one reference, one grid: the same bias for all).
  const std::vector<IcpResult> fine = RunIcps(centred.points, batch, mo.fine);
  for (size_t i = 0; i < batch.size(); ++i) alternatives[batch[i].reference].push_back(fine[i]);
  for (int r = 0; r < n_refs; ++r) {
    SortByFitness(alternatives[r]);
    centred_pose[r] = alternatives[r].front().pose;
  }
  return alternatives;
}

// Exact ICP for the refine_candidates best references by exact fitness, then the view check
// among them and their other multi-start results; the reference it chose, or -1.
int Recognizer::RefineBest(const Cloud& centred, const geometry::NeighbourSearch* seen,
                           const std::vector<std::vector<IcpResult>>& alternatives,
                           std::vector<Pose>& centred_pose, std::vector<Candidate>& cands,
                           std::vector<Hypothesis>& ambiguous) {
  const int n_refs = int(references_.size());
  std::vector<int> order(n_refs);
  for (int i = 0; i < n_refs; ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return cands[a].fitness < cands[b].fitness; });
  const int k = std::min(n_refs, std::max(1, options_.refine_candidates));
  // Hypotheses of the k best references: the best pose, then the other multi-start results.
  std::vector<std::vector<Hypothesis>> hyps(k);
  ParallelFor(k, options_.threads, [&](int i) {
    if (deadline_.Passed()) return;  // the search's (or the multi-start's) pose stands
    const int r = order[i];
    const Reference& ref = references_[r];
    const IcpResult icp = RefineIcp(*ref.index, ref.points, centred.points, centred_pose[r]);
    centred_pose[r] = icp.pose;
    cands[r].fitness = icp.fitness;
    cands[r].refined = true;
    hyps[i].push_back({r, icp.pose, icp.fitness, 0.0, true});
    // The other multi-start results at their grid poses (exact fitness, no ICP yet: only a
    // pose the view check picks gets the exact ICP).
    if (options_.view_margin > 0)
      for (size_t a = 1; a < alternatives[r].size(); ++a)
        hyps[i].push_back(
            {r, alternatives[r][a].pose,
             TargetCentricFitness(*ref.index, centred.points, alternatives[r][a].pose), 0.0,
             false});
  });
  double best_f = std::numeric_limits<double>::infinity();
  for (const auto& h : hyps)
    for (const Hypothesis& x : h)
      if (x.refined) best_f = std::min(best_f, x.fitness);
  std::vector<Hypothesis> close;
  for (const auto& h : hyps)
    for (const Hypothesis& x : h)
      if (x.fitness <= best_f * (1.0 + options_.view_margin)) close.push_back(x);
  if (!seen || close.size() < 2 || deadline_.Passed()) return -1;
  const int view_winner = ViewCheck(centred, *seen, best_f, close, centred_pose, cands);
  if (options_.ambiguity_margin > 0) {
    int winner = view_winner;
    if (winner < 0)
      for (const Hypothesis& x : close)
        if (x.refined && (winner < 0 || x.fitness < cands[winner].fitness)) winner = x.ref;
    ambiguous = Ambiguous(winner, close, centred_pose, cands);
  }
  return view_winner;
}

// Distinct poses of the winner among the near-ties that explain the view about as well: what the
// kept part of an object cannot decide (a handle, knob or spout cut away; a symmetric remnant).
std::vector<Recognizer::Hypothesis> Recognizer::Ambiguous(
    int winner, const std::vector<Hypothesis>& close, const std::vector<Pose>& centred_pose,
    const std::vector<Candidate>& cands) const {
  const Reference& ref = references_[winner];
  const bool symmetric = db_.models[winner].symmetric;
  const std::vector<Point> probe = Subsample(ref.points, 500);
  auto distinct = [&](const Pose& a, const Pose& b) {
    if (!symmetric) return !geometry::SamePose(a, b, {5.0, 0.005});
    // ADD-S of a against b over the reference (poses map the centred reference).
    const Pose back = b.Inverse() * a;
    double sum = 0.0;
    for (const Point& p : probe) {
      double d2 = 0.0;
      ref.index->Nearest(back * p.cast<double>(), &d2);
      sum += std::sqrt(d2);
    }
    return sum / double(probe.size()) > 0.1 * ref.diameter;
  };
  const double f = cands[winner].fitness, u = std::max(0.0, cands[winner].unexplained);
  std::vector<Hypothesis> out;
  std::vector<Hypothesis> sorted = close;
  std::sort(sorted.begin(), sorted.end(),
            [](const Hypothesis& a, const Hypothesis& b) { return a.fitness < b.fitness; });
  for (const Hypothesis& x : sorted) {
    if (x.ref != winner || x.fitness > f * (1.0 + options_.ambiguity_margin) ||
        x.unexplained > u + options_.view_min_gain || !distinct(x.pose, centred_pose[winner]))
      continue;
    if (std::all_of(out.begin(), out.end(),
                    [&](const Hypothesis& o) { return distinct(x.pose, o.pose); }))
      out.push_back(x);
  }
  return out;
}

// The target-centric fitness cannot tell a partial view's pose from one that puts surface where
// the view shows none: among the near-ties (`close`, within the margin of `best_f`), the posed
// reference that leaves the least unexplained wins when it gains view_min_gain; the reference
// it chose, or -1.
int Recognizer::ViewCheck(const Cloud& centred, const geometry::NeighbourSearch& seen,
                          double best_f, std::vector<Hypothesis>& close,
                          std::vector<Pose>& centred_pose, std::vector<Candidate>& cands) {
  auto unexplained = [&](const Hypothesis& x) {
    const Reference& ref = references_[x.ref];
    return UnexplainedFraction(seen, centred.points, ref.view_points, x.pose,
                               ViewTolerance(ref.diameter, best_f));
  };
  ParallelFor(int(close.size()), options_.threads,
              [&](int i) { close[i].unexplained = unexplained(close[i]); });
  // The lowest fitness, and the least unexplained (ties to the lower fitness).
  size_t lowest_f = 0, lowest_u = 0;
  while (!close[lowest_f].refined) ++lowest_f;  // the winner so far: a refined pose
  for (size_t i = 1; i < close.size(); ++i) {
    if (close[i].refined && close[i].fitness < close[lowest_f].fitness) lowest_f = i;
    if (close[i].unexplained < close[lowest_u].unexplained ||
        (close[i].unexplained == close[lowest_u].unexplained &&
         close[i].fitness < close[lowest_u].fitness))
      lowest_u = i;
  }
  cands[close[lowest_f].ref].unexplained = close[lowest_f].unexplained;
  if (lowest_u == lowest_f ||
      close[lowest_f].unexplained - close[lowest_u].unexplained < options_.view_min_gain)
    return -1;
  Hypothesis w = close[lowest_u];
  if (!w.refined) {  // the exact ICP, then the same test again
    const Reference& ref = references_[w.ref];
    const IcpResult icp = RefineIcp(*ref.index, ref.points, centred.points, w.pose);
    w.pose = icp.pose;
    w.fitness = icp.fitness;
    w.unexplained = unexplained(w);
  }
  if (w.fitness > best_f * (1.0 + options_.view_margin) ||
      close[lowest_f].unexplained - w.unexplained < options_.view_min_gain)
    return -1;
  centred_pose[w.ref] = w.pose;
  cands[w.ref].fitness = w.fitness;
  cands[w.ref].unexplained = w.unexplained;
  cands[w.ref].refined = true;
  return w.ref;
}

}  // namespace evorec::recognize
