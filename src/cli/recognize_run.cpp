#include "cli/recognize_run.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "cli/options.h"
#include "cli/result_json.h"
#include "core/deadline.h"
#include "core/log.h"
#include "optim/optimizer.h"
#ifdef EVOREC_HAVE_BASELINE
#include "baseline/fpfh.h"
#endif

namespace evorec::cli {
namespace {

std::string StatusName(optim::Status s) {
  switch (s) {
    case optim::Status::kTimeout:
      return "timeout";
    case optim::Status::kInterrupted:
      return "interrupted";
    default:
      return "ok";
  }
}

recognize::RecognizerOptions EvolutionaryOptions(const RecognizeArgs& a, bool per_target_budget) {
  recognize::RecognizerOptions opt;
  opt.search = optim::Params::Defaults(optim::ParseMethod(a.method));
  opt.search.population = a.particles;
  opt.search.generations = a.generations;
  opt.search.seed = a.seed;
  opt.search.time_budget_ms = a.time_budget_ms;
  // One target: the budget starts now, after loading, and the backend, the references' fields
  // and every stage count. Many: each Recognize call starts its own (the fields are shared).
  if (!per_target_budget) opt.deadline = Deadline(a.time_budget_ms);
  opt.swarms = a.swarms;
  opt.translation_range = a.translation_range;
  opt.max_target_points = opt.max_reference_points = a.max_points;
  opt.search_target_points = std::min(a.search_points, a.max_points);
  opt.refine = a.refine == "icp";
  opt.multistart_step_deg = a.multistart_step;
  opt.view_margin = a.view_margin;
  opt.covering_rotations = a.covering;
  opt.device_loop = a.device_loop;
  opt.max_range = a.max_range;
  return opt;
}

#ifdef EVOREC_HAVE_BASELINE
Outcome RunFpfh(const RecognizeArgs& a, const io::ModelDatabase& db, const Cloud& input) {
  baseline::FpfhOptions opt;
  if (a.method == "fpfh-prerejective") opt.variant = baseline::FpfhVariant::kPrerejective;
  opt.seed = a.seed;
  opt.time_budget_ms = a.time_budget_ms;
  if (a.refine == "none") opt.icp_iterations = 0;
  std::vector<baseline::NamedCloud> models;
  for (const io::Model& m : db.models) models.push_back({m.name, m.cloud});
  Outcome out{"cpu", "PCL", a.method, {}};
  recognize::RecognizeResult& r = out.result;
  Cloud target = input;
  r.dropped = DropNonFinite(target);
  for (const baseline::FpfhCandidate& c : baseline::RecognizeFpfh(models, target, opt)) {
    recognize::Candidate k;
    k.model = c.name;
    k.model_index = int(c.index);
    // FPFH aligned the points as stored (relative to each cloud's origin): back to file frames.
    k.pose = c.result.pose;
    k.pose.t += target.origin - k.pose.R * db.models[c.index].cloud.origin;
    k.fitness = c.result.fitness;
    k.rmse = std::sqrt(c.result.fitness);
    k.inlier_fraction = k.score = c.result.inlier_fraction;
    k.refined = c.result.icp_used;
    if (c.result.timed_out) r.status = optim::Status::kTimeout;
    if (!c.result.found) r.warnings.push_back(log::Printable(c.name) + ": no FPFH hypothesis found");
    r.timing.prepare += c.result.timing_ms.features;
    r.timing.search += c.result.timing_ms.consensus;
    r.timing.refine += c.result.timing_ms.icp;
    r.candidates.push_back(k);
  }
  return out;
}
#endif

}  // namespace

TargetRunner::TargetRunner(const RecognizeArgs& args, const io::ModelDatabase& db,
                           bool per_target_budget)
    : args_(args), db_(db), per_target_budget_(per_target_budget) {
  if (args.fpfh()) return;
  const recognize::RecognizerOptions opt = EvolutionaryOptions(args, per_target_budget);
  SetRunDeadline(opt.deadline);  // polled by the field build and the CPU fitness too
  fitness::BackendOptions bopt;
  bopt.kind = ParseBackend(args.backend);
  bopt.strategy = ParseStrategy(args.strategy);
  bopt.field_voxel = float(args.field_voxel);
  std::string note;
  backend_ = fitness::CreateBackend(bopt, &note);
  if (!note.empty()) log::Info(note);
  recognizer_ = std::make_unique<recognize::Recognizer>(db, *backend_, opt);
}

TargetRunner::~TargetRunner() = default;

Outcome TargetRunner::Run(const Cloud& target, bool generation_progress) {
#ifdef EVOREC_HAVE_BASELINE
  if (args_.fpfh()) return RunFpfh(args_, db_, target);
#endif
  if (per_target_budget_) SetRunDeadline(Deadline(args_.time_budget_ms));
  const bool progress = generation_progress && log::ProgressEnabled();
  Outcome out{backend_->name(), backend_->device(), optim::MethodName(optim::ParseMethod(args_.method)),
              {}};
  out.result = recognizer_->Recognize(target, [&](int g, double best) {
    if (progress)
      std::fprintf(stderr, "\rgeneration %d/%d  best fitness %.3e", g, args_.generations, best);
  });
  if (progress) std::fprintf(stderr, "\n");
  return out;
}

nlohmann::ordered_json RecognizeJson(const RecognizeArgs& a, const Outcome& o, const Cloud& target,
                                     const TargetContext& context) {
  const recognize::RecognizeResult& r = o.result;
  nlohmann::ordered_json out = ResultSkeleton("recognize", StatusName(r.status), a.seed);
  out["backend"] = {{"name", o.backend},
                    {"device", o.device},
                    {"strategy", a.strategy},
                    {"device_loop", r.device_loop}};
  out["models"] = ModelsField(a.models);
  out["method"] = o.method;
  out["timing_ms"] = {{"load", context.load_ms},
                      {"prepare", r.timing.prepare},
                      {"search", r.timing.search},
                      {"refine", r.timing.refine},
                      {"total", context.total_ms}};
  out["input"] = {
      {"points", target.size()}, {"dropped_nan", r.dropped.nan}, {"dropped_inf", r.dropped.inf}};
  if (!context.bop_input.is_null()) out["input"]["bop"] = context.bop_input;
  out["search"] = {{"particles", a.particles},
                   {"generations", r.generations},
                   {"swarms", a.swarms},
                   {"evaluations", r.evaluations}};
  for (const auto& w : context.warnings) out["warnings"].push_back(w);
  for (const auto& w : r.warnings) out["warnings"].push_back(w);
  if (!r.ambiguous.empty())
    out["warnings"].push_back(
        "pose ambiguous: " + std::to_string(r.ambiguous.size()) + " other pose(s) of " +
        log::Printable(r.candidates.front().model) +
        " explain the view as well as the one returned (what is visible cannot tell them "
        "apart, e.g. a handle or knob out of view); they are listed in "
        "detections[0].alternatives");
  if (r.dropped.nan + r.dropped.inf > 0)
    out["warnings"].push_back("dropped " + std::to_string(r.dropped.nan) + " NaN and " +
                              std::to_string(r.dropped.inf) + " Inf target points");
  for (size_t i = 0; i < r.candidates.size(); ++i) {
    const recognize::Candidate& c = r.candidates[i];
    nlohmann::ordered_json j = {{"model", c.model},
                                {"score", c.score},
                                {"fitness", c.fitness},
                                {"inlier_fraction", c.inlier_fraction},
                                {"rmse", c.rmse}};
    j.update(PoseJson(c.pose));
    j["refined"] = c.refined;
    if (i == 0) {
      nlohmann::ordered_json d = j;
      d["margin"] = r.margin();
      if (r.candidates.size() > 1) d["runner_up"] = r.candidates[1].model;
      d["ambiguous"] = !r.ambiguous.empty();
      d["alternatives"] = nlohmann::ordered_json::array();
      for (const recognize::AlternativePose& alt : r.ambiguous) {
        nlohmann::ordered_json a = {{"fitness", alt.fitness}, {"unexplained", alt.unexplained}};
        a.update(PoseJson(alt.pose));
        d["alternatives"].push_back(a);
      }
      out["detections"].push_back(d);
    }
    out["candidates"].push_back(j);
  }
  return out;
}

std::string RecognizeSummary(const Outcome& o, double total_ms) {
  const recognize::RecognizeResult& r = o.result;
  const recognize::Candidate& best = r.candidates.front();
  std::ostringstream summary;
  summary << "recognized " << log::Printable(best.model) << " (fitness " << best.fitness
          << " m^2, rmse " << best.rmse * 1000 << " mm, margin " << r.margin() << ") in "
          << total_ms << " ms on " << o.backend
          << (r.status == optim::Status::kTimeout ? " (timeout)" : "");
  const Eigen::AngleAxisd aa(best.pose.R);
  summary << "\npose: t = (" << best.pose.t.x() << ", " << best.pose.t.y() << ", "
          << best.pose.t.z() << ") m, R = " << aa.angle() * 180.0 / M_PI << " deg about ("
          << aa.axis().x() << ", " << aa.axis().y() << ", " << aa.axis().z() << ")";
  return summary.str();
}

}  // namespace evorec::cli
