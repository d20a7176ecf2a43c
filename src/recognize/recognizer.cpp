#include "recognize/recognizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/interrupt.h"
#include "core/metrics.h"
#include "core/parallel.h"
#include "optim/encoding.h"
#include "recognize/icp.h"
#ifdef EVOREC_HAVE_RESIDENT
#include "core/log.h"
#include "resident/resident.h"
#endif

namespace evorec::recognize {
namespace {

// Sampling spacing and a few mm of sensor noise stay well inside 2.5 % of an object's size.
constexpr double kInlierDiameterFraction = 0.025;

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Drops points farther than `range` from the per-axis median, which one wild point cannot move
// (the mean, used for centring, can: a point at 1e30 would drag it there).
size_t DropFarPoints(Cloud& cloud, double range) {
  if (cloud.empty()) return 0;
  Eigen::Vector3d median;
  std::vector<float> axis(cloud.size());
  for (int a = 0; a < 3; ++a) {
    for (size_t i = 0; i < cloud.size(); ++i) axis[i] = cloud.points[i][a];
    std::nth_element(axis.begin(), axis.begin() + long(axis.size() / 2), axis.end());
    median[a] = axis[axis.size() / 2];
  }
  const bool normals = cloud.has_normals();
  size_t w = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if ((cloud.points[i].cast<double>() - median).norm() > range) continue;
    cloud.points[w] = cloud.points[i];
    if (normals) cloud.normals[w] = cloud.normals[i];
    ++w;
  }
  const size_t dropped = cloud.size() - w;
  cloud.points.resize(w);
  if (normals) cloud.normals.resize(w);
  return dropped;
}

}  // namespace

double ViewTolerance(double diameter, double fitness) {
  return std::max(kInlierDiameterFraction * diameter, 2.0 * std::sqrt(std::max(0.0, fitness)));
}

std::vector<Point> Subsample(const std::vector<Point>& points, size_t max_points) {
  if (max_points == 0 || points.size() <= max_points) return points;
  std::vector<Point> out;
  out.reserve(max_points);
  // A fractional stride spreads the subsample over the whole file order (scan lines, faces).
  const double step = double(points.size()) / double(max_points);
  for (size_t i = 0; i < max_points; ++i) out.push_back(points[size_t(double(i) * step)]);
  return out;
}

Recognizer::Recognizer(const io::ModelDatabase& db, fitness::Backend& backend,
                       RecognizerOptions options)
    : db_(db), backend_(backend), options_(std::move(options)) {
  if (db.models.empty()) Fail(ExitCode::kDataErr, "model database '" + db.folder + "' is empty");
  double largest = 0.0;
  for (const io::Model& m : db.models) largest = std::max(largest, m.diameter);
  if (options_.covering_rotations > 0) covering_ = SpreadRotations(options_.covering_rotations);
  max_range_ = options_.max_range > 0 ? options_.max_range : std::max(1.0, 10.0 * largest);
  for (const io::Model& m : db.models) {
    Reference ref;
    ref.centroid = m.centroid;
    ref.diameter = m.diameter;
    Cloud centred = Translated(m.cloud, m.centroid);
    ref.points = Subsample(centred.points, options_.max_reference_points);
    ref.index = std::make_shared<const NearestIndex>(ref.points);
    ref.axes = PrincipalAxes(ref.points);
    ref.view_points = Subsample(ref.points, 1000);
    Cloud upload;
    upload.points = ref.points;
    backend_.AddReference(upload);
    references_.push_back(std::move(ref));
  }
#ifdef EVOREC_HAVE_RESIDENT
  // The device loop runs on the backend's device, over the references just uploaded to it.
  std::string why;
  const fitness::BackendKind kind = backend_.kind();
  if (options_.device_loop && backend_.strategy() == fitness::Strategy::kField &&
      kind != fitness::BackendKind::kCpu && resident::Supports(options_.search, &why)) {
    try {
      resident::EngineOptions eo;
      eo.texture = kind == fitness::BackendKind::kCuda;  // measured faster; ranking is exact anyway
      eo.texture_half = eo.texture;
      engine_ = resident::CreateEngine(backend_, eo);
    } catch (const Error& e) {
      log::Warn(std::string("device loop unavailable, using the host loop: ") + e.what());
    }
  } else if (options_.device_loop) {
    log::Warn("device loop needs a cuda or opencl backend with the field strategy" +
              (why.empty() ? std::string() : " and a search it can run (" + why + ")") +
              "; using the host loop");
  }
#endif
}

RecognizeResult Recognizer::Recognize(const Cloud& input, const optim::Progress& progress) {
  RecognizeResult result;
  deadline_ = options_.deadline.active() ? options_.deadline : Deadline(options_.search.time_budget_ms);
  auto t0 = std::chrono::steady_clock::now();
  Cloud target = input;
  result.dropped = DropNonFinite(target);
  const size_t far = DropFarPoints(target, max_range_);
  if (far > 0)
    result.warnings.push_back("dropped " + std::to_string(far) + " target points farther than " +
                              std::to_string(max_range_) +
                              " m from the target's median (--max-range)");
  if (target.size() < 3)
    Fail(ExitCode::kDataErr,
         "target has " + std::to_string(target.size()) + " finite points; at least 3 are needed");
  const Eigen::Vector3d target_centroid = Centroid(target);  // caller's frame: origin folded in
  Cloud centred = Translated(target, target_centroid);
  centred.points = Subsample(centred.points, options_.max_target_points);
  centred.normals.clear();
  Cloud search_target;
  search_target.points = Subsample(centred.points, options_.search_target_points);
  // On a GPU the exact ranking is one brute-force batch on the backend (the CPU's exact nearest
  // queries for ten references took ~70 ms on the H100's host); it needs the whole target there.
  const bool rank_on_device = backend_.on_gpu();
  backend_.SetTarget(search_target);  // the device loop's too: it runs on the backend's clouds
  result.timing.prepare = MsSince(t0);

  // One box per (reference, swarm); rows of the batch are box-major.
  const int n_refs = int(references_.size());
  const int swarms = std::max(1, options_.swarms);
  const int pop = options_.search.population;
  const std::vector<optim::Box> boxes(size_t(n_refs) * swarms,
                                      optim::RigidBox(options_.translation_range));
  std::vector<fitness::PoseQuery> queries;
  std::vector<float> values;
  auto batch = [&](const std::vector<optim::Vec>& x, std::vector<double>& f) {
    queries.resize(x.size());
    for (size_t i = 0; i < x.size(); ++i)
      queries[i] = fitness::QueryFor(int(i / size_t(pop)) / swarms, optim::DecodeRigid(x[i]));
    backend_.EvaluateTargetCentric(queries, values);
    f.assign(values.begin(), values.end());
  };
  t0 = std::chrono::steady_clock::now();
  optim::RunResult run;
#ifdef EVOREC_HAVE_RESIDENT
  if (engine_) {
    std::vector<int> swarm_reference(boxes.size());
    for (size_t s = 0; s < boxes.size(); ++s) swarm_reference[s] = int(s) / swarms;
    resident::ResidentResult dev = engine_->Run(options_.search, boxes, swarm_reference);
    run.swarms = std::move(dev.swarms);
    run.generations = dev.generations;
    run.evaluations = dev.evaluations;
    run.fitness_calls = 1;
    result.device_loop = true;
    if (progress) {
      double best = std::numeric_limits<double>::infinity();
      for (const optim::SwarmResult& sw : run.swarms) best = std::min(best, sw.best_f);
      progress(run.generations, best);
    }
  }
#endif
  optim::Params search = options_.search;
  search.time_budget_ms = deadline_.RemainingMs();  // what loading and preparing left
  bool searched = true;
  try {
    if (!engine_) run = optim::Optimize(search, boxes, batch, progress);
  } catch (const DeadlinePassed&) {  // the budget ran out before the first generation
    searched = false;
    run.status = optim::Status::kTimeout;
  }
  result.timing.search = MsSince(t0);
  result.status = run.status;
  result.generations = run.generations;
  result.evaluations = run.evaluations;

  // Best swarm per reference, in centroid frames.
  std::vector<Candidate> cands(n_refs);
  std::vector<Pose> centred_pose(n_refs);
  for (int r = 0; r < n_refs; ++r) {
    const optim::SwarmResult* best = nullptr;
    cands[r].model = db_.models[r].name;
    cands[r].model_index = r;
    if (!searched) continue;  // centroid on centroid, unrotated: the only guess there is
    for (int s = 0; s < swarms; ++s) {
      const auto& sw = run.swarms[size_t(r) * swarms + s];
      if (!best || sw.best_f < best->best_f) best = &sw;
    }
    cands[r].fitness = best->best_f;
    centred_pose[r] = optim::DecodeRigid(best->best_x);
  }

  // Multi-start refinement of every reference on grid pairs (cheap), then the exact ranking.
  t0 = std::chrono::steady_clock::now();
  const bool usable = result.status != optim::Status::kInterrupted;
  std::unique_ptr<NearestIndex> seen;  // the target, for the view check's scores
  if (options_.refine && options_.view_margin > 0 && usable && !deadline_.Passed())
    seen = std::make_unique<NearestIndex>(centred.points);
  std::vector<std::vector<IcpResult>> alternatives(n_refs);
  if (options_.refine && options_.multistart_step_deg > 0 && usable && !deadline_.Passed())
    alternatives = MultiStart(centred, seen.get(), run, cands, centred_pose);

  // Out of time: the ranking and scores on the search's subsample, 4x fewer queries.
  const Cloud& scored = deadline_.Passed() ? search_target : centred;
  // Rank on the exact fitness (the search may have used the field's approximation), then ICP
  // the most promising references, so a near-miss of the search cannot lose the ranking to a
  // reference that merely converged better.
  if (rank_on_device) {
    backend_.SetTarget(centred);
    queries.resize(n_refs);
    for (int r = 0; r < n_refs; ++r) queries[r] = fitness::QueryFor(r, centred_pose[r]);
    backend_.EvaluateTargetCentricExact(queries, values);
    for (int r = 0; r < n_refs; ++r) cands[r].fitness = values[r];
  } else {
    ParallelFor(n_refs, options_.threads, [&](int r) {
      cands[r].fitness =
          TargetCentricFitness(*references_[r].index, scored.points, centred_pose[r]);
    });
  }
  std::vector<Hypothesis> ambiguous;  // in centroid frames
  const int view_winner = options_.refine && usable ? RefineBest(centred, seen.get(), alternatives,
                                                                 centred_pose, cands, ambiguous)
                                                    : -1;
  result.timing.refine = MsSince(t0);

  std::vector<uint32_t> inliers;
  if (rank_on_device) {
    std::vector<float> distance(n_refs);
    queries.resize(n_refs);
    for (int r = 0; r < n_refs; ++r) {
      queries[r] = fitness::QueryFor(r, centred_pose[r]);
      distance[r] = float(kInlierDiameterFraction * references_[r].diameter);
    }
    backend_.EvaluateTargetCentricExact(queries, values, &distance, &inliers);
  }
  ParallelFor(n_refs, options_.threads, [&](int r) {
    // Undo the centroid frames: p_target = R (p_model - c_R) + t + c_T.
    const Pose& m = centred_pose[r];
    Candidate& c = cands[r];
    c.pose.R = m.R;
    c.pose.t = m.t + target_centroid - m.R * references_[r].centroid;
    c.rmse = std::sqrt(std::max(0.0, c.fitness));
    c.inlier_fraction = rank_on_device
                            ? double(inliers[r]) / double(centred.size())
                            : InlierFraction(*references_[r].index, scored.points, m,
                                             kInlierDiameterFraction * references_[r].diameter);
    c.score = c.inlier_fraction;
  });
  std::stable_sort(cands.begin(), cands.end(),
                   [](const Candidate& a, const Candidate& b) { return a.fitness < b.fitness; });
  if (view_winner >= 0) {  // best first: the view check's choice, then the rest by fitness
    auto it = std::find_if(cands.begin(), cands.end(),
                           [&](const Candidate& c) { return c.model_index == view_winner; });
    std::rotate(cands.begin(), it, it + 1);
  }
  result.candidates = std::move(cands);
  // A stage skipped or cut for the deadline: the best result so far, marked as such.
  if (deadline_.Passed() && result.status == optim::Status::kOk) result.status = optim::Status::kTimeout;
  for (const Hypothesis& h : ambiguous) {
    const Reference& ref = references_[h.ref];
    AlternativePose a;
    a.pose.R = h.pose.R;
    a.pose.t = h.pose.t + target_centroid - h.pose.R * ref.centroid;
    a.fitness = h.fitness;
    a.unexplained = h.unexplained;
    result.ambiguous.push_back(a);
  }
  return result;
}

// The search's restarts and its best pose turned about the principal axes (and the covering
// starts), so a reference whose body fits with a handle or spout turned away (a basin ICP
// cannot leave) still gets its true pose. Every distinct result per reference, best first (grid
// fitness); centred_pose[r] becomes the best.
std::vector<std::vector<IcpResult>> Recognizer::MultiStart(const Cloud& centred,
                                                           const NearestIndex* seen,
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
  const std::vector<Point> screen_target = Subsample(centred.points, 200);
  ParallelFor(n_refs, options_.threads, [&](int r) {
    if (Interrupted() || deadline_.Passed()) return;  // keeps the search's pose
    Reference& ref = references_[r];
    // Built on first use (after the search, where a signal is polled between references).
    if (!ref.grid)
      ref.grid = std::make_shared<const ClosestPointGrid>(ref.points, ref.diameter / 50.0,
                                                          0.15 * ref.diameter);
    const Pose base = GridIcp(*ref.grid, ref.points, centred.points, centred_pose[r]).pose;
    std::vector<Pose> starts = {base};
    for (int s = 0; s < swarms; ++s)
      starts.push_back(optim::DecodeRigid(run.swarms[size_t(r) * swarms + s].best_x));
    const std::vector<Pose> turned =
        RotatedStarts(base, ref.axes, Eigen::Vector3d::Zero(), options_.multistart_step_deg);
    starts.insert(starts.end(), turned.begin(), turned.end());
    if (!covering_.empty()) {
      const std::vector<Pose> cover =
          CoveringStarts(Subsample(ref.points, 300), screen_target, covering_);
      const std::vector<Pose> kept =
          ScreenStarts(*ref.grid, ref.points, screen_target, cover, options_.covering_keep);
      starts.insert(starts.end(), kept.begin(), kept.end());
    }
    MultiStartOptions ro = mo;
    if (seen) {
      const double tau = ViewTolerance(ref.diameter, cands[r].fitness);
      ro.view = [&, tau](const Pose& p) {
        return UnexplainedFraction(*seen, centred.points, ref.view_points, p, tau);
      };
      ro.view_margin = 1.5 * options_.view_margin;
    }
    alternatives[r] =
        MultiStartIcpAll(*ref.index, *ref.grid, ref.points, centred.points, starts, ro);
    centred_pose[r] = alternatives[r].front().pose;
  });
  return alternatives;
}

// Exact ICP for the refine_candidates best references by exact fitness, then the view check
// among them and their other multi-start results; the reference it chose, or -1.
int Recognizer::RefineBest(const Cloud& centred, const NearestIndex* seen,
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
    if (!symmetric) return RotationErrorDeg(a, b) > 5.0 || (a.t - b.t).norm() > 0.005;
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
int Recognizer::ViewCheck(const Cloud& centred, const NearestIndex& seen, double best_f,
                          std::vector<Hypothesis>& close, std::vector<Pose>& centred_pose,
                          std::vector<Candidate>& cands) {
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
