// Detect(): the stages of stages.h in order. Per explain-away round: the points no accepted
// detection explains -> propose -> refine -> verify -> select; then, opt-in, the accepted
// detections' regions proposed again with every model (compete); then the final selection.
#include "detect/detector.h"

#include <algorithm>
#include <future>

#include "core/deadline.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "detect/preprocess.h"
#include "detect/stages.h"

namespace evorec::detect {
namespace {

using namespace stages;

// The round's input: what is left of the scene and its clusters; false when too little is.
bool StartRound(int index, const WorkingScene& ws, const std::vector<bool>& taken, Run& run,
                Round& round) {
  const DetectOptions& o = run.o;
  if (Interrupted()) {
    run.res.status = optim::Status::kInterrupted;
    return false;
  }
  round.index = index;
  round.left_ms = o.time_budget_ms > 0 ? o.time_budget_ms - MsSince(run.t0) : 0.0;
  if (o.time_budget_ms > 0 && round.left_ms <= 0) {
    run.res.status = optim::Status::kTimeout;
    return false;
  }
  for (size_t i = 0; i < ws.objects.size(); ++i)
    if (!taken[i]) round.rest.points.push_back(ws.objects.points[i]);
  if (round.rest.size() < o.verify.min_inliers) return false;
  round.started = Clock::now();
  run.backend.SetTarget(round.rest);
  // Seeds: per model, the clusters of what is left. While nothing is taken that is the whole
  // scene, whose components the scene stage found: the same clusters in the same order (the
  // size filter keeps the stable size order), without another pass over every point.
  if (round.rest.size() == ws.objects.size()) {
    for (const std::vector<int>& c : ws.components)
      if (c.size() >= o.verify.min_inliers) round.clusters.push_back(c);
  } else {
    round.clusters =
        EuclideanClusters(round.rest.points, ws.cluster_tolerance, o.verify.min_inliers);
  }
  return true;
}

void Report(const std::vector<Hypothesis>& accepted, std::vector<Hypothesis>& rejected,
            const std::vector<Hypothesis>& lost, const std::vector<Slot>& slots,
            const io::ModelDatabase& db, const WorkingScene& ws, Run& run) {
  DetectResult& res = run.res;
  for (const Hypothesis& h : accepted) res.detections.push_back(ToDetection(h, slots, db, ws));
  std::stable_sort(rejected.begin(), rejected.end(), [](const Hypothesis& a, const Hypothesis& b) {
    return a.evidence.score > b.evidence.score;
  });
  for (size_t i = 0; i < rejected.size() && i < 10; ++i)
    res.candidates.push_back(ToDetection(rejected[i], slots, db, ws));
  if (run.o.keep_rejected) {
    for (const Hypothesis& h : rejected) res.rejected.push_back(ToDetection(h, slots, db, ws));
    for (const Hypothesis& h : lost) res.rejected.push_back(ToDetection(h, slots, db, ws));
  }
  std::stable_sort(res.detections.begin(), res.detections.end(),
                   [](const Detection& a, const Detection& b) { return a.score > b.score; });
}

}  // namespace

DetectResult Detect(const io::ModelDatabase& db, const Cloud& input, const DetectOptions& o,
                    fitness::Backend& backend, const DetectProgress& progress) {
  const auto t0 = Clock::now();
  const double cpu0 = CpuMs();
  ValidateOptions(o);
  if (db.models.empty())
    Fail(ExitCode::kDataErr, "models '" + db.folder +
                                 "': the database holds no model; expected "
                                 "model files (PLY, PCD, OBJ, STL, XYZ) or a models.json");
  DetectResult res;
  Run run{o, backend, res, t0, progress, {}};
  // The CPU fitness batches and the distance-field builds poll the run's deadline: a batch
  // that takes seconds (a sanitizer build, a slow machine) stops within one pose of it.
  const ScopedRunDeadline deadline(Deadline(o.time_budget_ms));
  DetectTiming& tm = res.timing;
  Eigen::Vector3d vp;
  if (!FilterScene(input, o.scene, res, &vp)) {
    res.timing.total = res.timing.prepare = MsSince(t0);
    return res;
  }
  const std::vector<double> diameters = ModelDiameters(db);
  // The models are prepared beside the scene (independent; the scene stage uses no backend),
  // so prepare_scene + prepare_models may exceed prepare.
  auto models = std::async(std::launch::async, [&] {
    const auto start = Clock::now();
    std::vector<Slot> s = PrepareModels(db, diameters, o, backend);
    tm.prepare_models = MsSince(start);
    return s;
  });
  WorkingScene ws;
  PrepareScene(vp, diameters, run, ws);
  ws.ctx.cpu_ns = ws.quick_ctx.cpu_ns = &ws.verify_ns;
  tm.prepare_scene = MsSince(t0);
  const std::vector<Slot> slots = models.get();
  tm.prepare = MsSince(t0);

  std::vector<bool> taken(ws.objects.size(), false);
  std::vector<Hypothesis> accepted, rejected, pool;
  const size_t max_instances =
      o.select.max_instances > 0 ? size_t(o.select.max_instances) : SIZE_MAX;
  for (int index = 0; index < o.select.max_rounds && accepted.size() < max_instances; ++index) {
    Round round;
    if (!StartRound(index, ws, taken, run, round)) break;
    std::vector<Proposal> proposals;
    const double cpu_search = CpuMs();
    bool proposed = false;
    try {
      proposed = Propose(round, slots, ws, run, proposals);
    } catch (const DeadlinePassed&) {  // the round's distance field was cut short
      res.status = optim::Status::kTimeout;
      res.timing.search += MsSince(round.started);
    }
    tm.search_cpu += CpuMs() - cpu_search;
    if (!proposed) break;
    const auto t_refine = Clock::now();
    const double cpu_refine = CpuMs();
    std::vector<Hypothesis> refined;
    try {  // a generator's round evaluates its first fitness (and builds the field) here
      refined = Refine(round, proposals, slots, ws, run, rejected);
    } catch (const DeadlinePassed&) {
      res.status = optim::Status::kTimeout;
      break;
    }
    for (Hypothesis& h : refined) Judge(h, o.verify);
    const auto t_select = Clock::now();
    const double cpu_select = CpuMs();
    const size_t fresh =
        SelectRound(index, std::move(refined), slots, ws, o, taken, accepted, rejected, pool);
    tm.select += MsSince(t_select);
    tm.select_cpu += CpuMs() - cpu_select;
    tm.refine += MsSince(t_refine);
    tm.refine_cpu += CpuMs() - cpu_refine;
    if (fresh == 0 || res.status == optim::Status::kTimeout) break;
  }
  if (o.compete.enabled && res.status == optim::Status::kOk) {
    std::vector<Hypothesis> unused;
    try {
      Compete(FinalSelect(pool, o.select, unused), slots, ws, run, pool, rejected);
    } catch (const DeadlinePassed&) {
      res.status = optim::Status::kTimeout;
    }
  }
  std::vector<Hypothesis> lost;  // passed a round but lost the final selection
  accepted = FinalSelect(std::move(pool), o.select, lost);
  if (res.status != optim::Status::kInterrupted)
    Report(accepted, rejected, lost, slots, db, ws, run);
  tm.verify_cpu = 1e-6 * double(ws.verify_ns.load());
  tm.total = MsSince(t0);
  tm.total_cpu = CpuMs() - cpu0;
  return res;
}

}  // namespace evorec::detect
