// Stage "propose": pose hypotheses for one round, best first. The default is many swarms per
// model, seeded at the scene's clusters and run in lockstep (one batched reference-centric
// fitness call per generation); optionally principal-axis proposals; an external generator
// (the FPFH baseline) instead of them or beside them (ProposeOptions::generator_mode).
#include <algorithm>
#include <array>
#include <map>

#include "core/deadline.h"
#include "core/interrupt.h"
#include "detect/stages.h"
#include "detect/swarm_search.h"
#include "geometry/principal_axes.h"
#include "optim/encoding.h"
#include "search/pose_search.h"

namespace evorec::detect::stages {
namespace {

optim::Box PaddedBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double pad) {
  optim::Box box = optim::RigidBox(1.0);
  for (int a = 0; a < 3; ++a) box.lower[3 + a] = lo[a] - pad, box.upper[3 + a] = hi[a] + pad;
  return box;
}

// A cluster larger than the model (several objects, or a big one): one seed per occupied
// cell of a grid of the model's radius, the best-filled cells first.
std::vector<optim::Box> GridBoxes(const std::vector<Point>& pts, const std::vector<int>& cluster,
                                  const Bounds& b, const Slot& slot, size_t min_points,
                                  int max_seeds, double pad) {
  const double cell = slot.radius;
  std::map<std::array<int64_t, 3>, std::pair<Bounds, size_t>> cells;
  for (int i : cluster) {
    const Eigen::Vector3d p = pts[i].cast<double>();
    std::array<int64_t, 3> k;
    for (int a = 0; a < 3; ++a) k[a] = int64_t(std::floor((p[a] - b.min[a]) / cell));
    auto [it, fresh] = cells.try_emplace(k, Bounds{p, p}, 0);
    it->second.first.min = it->second.first.min.cwiseMin(p);
    it->second.first.max = it->second.first.max.cwiseMax(p);
    ++it->second.second;
  }
  std::vector<std::pair<size_t, Bounds>> ranked;
  for (const auto& [k, v] : cells)
    if (v.second >= min_points) ranked.emplace_back(v.second, v.first);
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& x, const auto& y) { return x.first > y.first; });
  if (int(ranked.size()) > max_seeds) ranked.resize(size_t(max_seeds));
  std::vector<optim::Box> boxes;
  for (const auto& [count, cb] : ranked) boxes.push_back(PaddedBox(cb.min, cb.max, pad));
  return boxes;
}

std::vector<optim::Box> SeedBoxes(const std::vector<Point>& pts, const std::vector<int>& cluster,
                                  const Slot& slot, size_t min_points, int max_seeds,
                                  double min_fraction) {
  Bounds b;
  b.min = b.max = pts[cluster[0]].cast<double>();
  for (int i : cluster) {
    b.min = b.min.cwiseMin(pts[i].cast<double>());
    b.max = b.max.cwiseMax(pts[i].cast<double>());
  }
  // A cluster much smaller than the model cannot be most of a visible instance of it.
  if (b.Extent().norm() < min_fraction * slot.diameter) return {};
  if (b.Extent().maxCoeff() > 1.5 * slot.diameter)
    return GridBoxes(pts, cluster, b, slot, min_points, max_seeds, 0.5 * slot.radius);
  return {CentroidBox(b, slot)};
}

bool GeneratorProposals(const Round& round, const std::vector<Slot>& slots, const WorkingScene& ws,
                        Run& run, std::vector<Proposal>& out) {
  return RegionGeneratorProposals(round, round.rest.points, slots, ws, run, out);
}

// Every swarm of every model in one lockstep optimization; their best poses, best first.
bool SwarmProposals(const Round& round, const std::vector<Slot>& slots, const WorkingScene& ws,
                    Run& run, std::vector<Proposal>& out) {
  const DetectOptions& o = run.o;
  std::vector<optim::Box> boxes;
  std::vector<int> box_slot;
  for (size_t k = 0; k < slots.size(); ++k)
    for (const auto& cluster : round.clusters)
      for (const optim::Box& b :
           SeedBoxes(round.rest.points, cluster, slots[k], o.verify.min_inliers,
                     o.propose.max_seeds_per_cluster, o.propose.min_cluster_fraction))
        for (int r = 0; r < o.propose.swarms_per_seed; ++r)
          boxes.push_back(b), box_slot.push_back(int(k));
  return RunSwarms(round, slots, ws, run, boxes, box_slot, out);
}

// A cluster about the size of a model, with the model's axes laid along the cluster's (every
// sign, the two longest either way). An upright mallet whose swarms settle on its head with
// the handle astray is caught this way.
void AxisProposals(const Round& round, const std::vector<Slot>& slots, const WorkingScene& ws,
                   const ProposeOptions& o, std::vector<Proposal>& out) {
  const std::vector<Point>& pts = round.rest.points;
  for (const auto& cluster : round.clusters) {
    std::vector<Point> members;
    for (int i : cluster) members.push_back(pts[size_t(i)]);
    const geometry::PrincipalFrame frame = geometry::PrincipalAxesOf(members);
    const Eigen::Vector3d& c = frame.centroid;
    const Eigen::Matrix3d& A = frame.axes;
    const Bounds b = ComputeBounds(members);
    for (size_t k = 0; k < slots.size(); ++k) {
      const Slot& slot = slots[k];
      if (b.Extent().norm() < o.min_cluster_fraction * slot.diameter ||
          b.Extent().maxCoeff() > 1.5 * slot.diameter)
        continue;
      for (int swap = 0; swap < 2; ++swap) {
        Eigen::Matrix3d As = A;
        if (swap) As.col(1).swap(As.col(2));
        for (int sign = 0; sign < 4; ++sign) {
          Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
          D(1, 1) = (sign & 1) ? -1 : 1;
          D(2, 2) = (sign & 2) ? -1 : 1;
          Pose p;
          p.R = As * D * slot.axes.transpose();
          if (p.R.determinant() < 0)
            p.R = As * D * Eigen::Vector3d(-1, 1, 1).asDiagonal() * slot.axes.transpose();
          // The visible half lies towards the sensor: the centroid sits a bit behind.
          const Eigen::Vector3d away = (c - ws.viewpoint).normalized();
          p.t = c + 0.3 * slot.radius * away;
          out.push_back({int(k), p});
        }
      }
    }
  }
}

}  // namespace

optim::Box CentroidBox(const Bounds& b, const Slot& slot) {
  // The centroid of an instance lies within the model radius of each of its points: the
  // box shrinks to where that holds for the points' extremes (with a margin for noise).
  const double pad = 0.5 * slot.radius;
  const double reach = 1.1 * slot.radius;
  Eigen::Vector3d lo = b.min, hi = b.max;
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(b.min[a] - pad, b.max[a] - reach) + pad;
    hi[a] = std::min(b.max[a] + pad, b.min[a] + reach) - pad;
    if (lo[a] > hi[a]) lo[a] = hi[a] = 0.5 * (b.min[a] + b.max[a]);
  }
  return PaddedBox(lo, hi, pad);
}

// The generator's wall time counts as search only when it replaces the swarms (the swarms
// count their own round otherwise), its CPU time always as generator_cpu.
bool RegionGeneratorProposals(const Round& round, const std::vector<Point>& rest,
                              const std::vector<Slot>& slots, const WorkingScene& ws, Run& run,
                              std::vector<Proposal>& out) {
  GeneratorInput gi;
  gi.rest = &rest;
  gi.viewpoint = ws.viewpoint;
  for (const Slot& slot : slots) {
    gi.models.push_back(&slot.verify);
    gi.full.push_back(&slot.full);
    gi.diameters.push_back(slot.diameter);
    gi.centroids.push_back(slot.centroid);
  }
  gi.offset = ws.offset;
  gi.tau = ws.tau;
  gi.spacing = ws.spacing;
  gi.round = round.index;
  gi.over_budget = [&run] { return run.OverBudget(); };
  const auto started = Clock::now();
  const double cpu0 = CpuMs();
  for (const PoseHypothesis& h : run.o.propose.generator(gi))
    if (h.model >= 0 && h.model < int(slots.size())) out.push_back({h.model, h.pose});
  run.res.timing.generator_cpu += CpuMs() - cpu0;
  run.res.rounds = round.index + 1;
  const bool replaces = run.o.propose.generator_mode == GeneratorMode::kReplace;
  run.res.timing.search += MsSince(replaces ? round.started : started);
  if (Interrupted()) {
    run.res.status = optim::Status::kInterrupted;
    return false;
  }
  return true;
}

bool RunSwarms(const Round& round, const std::vector<Slot>& slots, const WorkingScene& ws, Run& run,
               const std::vector<optim::Box>& boxes, const std::vector<int>& box_slot,
               std::vector<Proposal>& out) {
  const DetectOptions& o = run.o;
  if (boxes.empty()) return false;
  DetectResult& res = run.res;
  res.swarms += int(boxes.size());

  optim::Params params = o.propose.search;
  params.seed = o.seed + 0x9E3779B97F4A7C15ULL * uint64_t(round.index);
  params.time_budget_ms = o.time_budget_ms > 0 ? round.left_ms : 0.0;
  std::vector<float> fit;
  std::vector<uint32_t> inl;
  const double search_tau2 = ws.search_tau * ws.search_tau;
  search::SearchRequest request;
  request.params = params;
  request.boxes = boxes;
  for (int k : box_slot) request.swarm_reference.push_back(slots[size_t(k)].reference);
  // Mean truncated distance of the visible points, minus the share of the model that lies on
  // the scene: a pose showing only a sliver of the model must not win by fitting it.
  request.objective = [&](const std::vector<fitness::PoseQuery>& queries,
                          const std::vector<int>& swarm, std::vector<double>& f) {
    run.backend.EvaluateReferenceCentric(queries, ws.search, fit, inl);
    f.resize(queries.size());
    for (size_t k = 0; k < queries.size(); ++k) {
      const double n = double(slots[size_t(box_slot[size_t(swarm[k])])].search.size());
      f[k] = double(fit[k]) / search_tau2 - double(inl[k]) / n;
    }
  };
  request.progress = [&](int g, double best) {
    if (run.progress) run.progress(round.index, g, best);
  };
  request.scene = fitness::SceneObjective{ws.search, search_tau2};  // the same, for the device loop
  const search::SearchResult found = SwarmSearch(run, params).Run(request);
  const optim::RunResult& result = found.run;
  res.evaluations += result.evaluations;
  res.generations += result.generations;
  res.rounds = round.index + 1;
  res.timing.search += MsSince(round.started);
  if (result.status == optim::Status::kInterrupted || Interrupted()) {
    res.status = optim::Status::kInterrupted;
    return false;
  }
  if (result.status == optim::Status::kTimeout) res.status = optim::Status::kTimeout;
  std::vector<size_t> order(boxes.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return result.swarms[a].best_f < result.swarms[b].best_f;
  });
  for (size_t s_i : order) {
    const optim::Vec& x = result.swarms[s_i].best_x;
    Pose pose = found.best[s_i];
    pose.t = Eigen::Vector3d(x[3], x[4], x[5]);
    out.push_back({box_slot[s_i], pose});
  }
  return true;
}

bool Propose(const Round& round, const std::vector<Slot>& slots, const WorkingScene& ws, Run& run,
             std::vector<Proposal>& out) {
  const ProposeOptions& o = run.o.propose;
  if (o.generator && o.generator_mode == GeneratorMode::kReplace)
    return GeneratorProposals(round, slots, ws, run, out) && !out.empty();
  // Union: the swarms' bests first (a budget cut in refine keeps them), then the generator's;
  // refine drops the generator's poses that repeat a swarm's.
  const bool swarmed = SwarmProposals(round, slots, ws, run, out);
  if (run.res.status == optim::Status::kInterrupted) return false;
  if (swarmed && o.axis_proposals) AxisProposals(round, slots, ws, o, out);
  if (o.generator && !run.OverBudget() && !GeneratorProposals(round, slots, ws, run, out))
    return false;
  return !out.empty();
}

}  // namespace evorec::detect::stages
