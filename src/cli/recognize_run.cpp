// `recognize` without its files (recognize_run.h): the options, their checks, the run, the JSON.
#include "cli/recognize_run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cli/cloud_checks.h"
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

// What both methods report, in the caller's coordinates.
struct Outcome {
  std::string backend, device, method;
  recognize::RecognizeResult result;
};

recognize::RecognizerOptions EvolutionaryOptions(const RecognizeArgs& a, bool per_target_budget) {
  recognize::RecognizerOptions opt;
  opt.search = optim::Params::Defaults(optim::ParseMethod(a.method));
  opt.search.population = a.particles;
  opt.search.generations = a.generations;
  opt.search.seed = a.seed;
  opt.search.time_budget_ms = a.time_budget_ms;
  // One target: started now, after loading, so the backend, the references' fields and every
  // stage count. Many: each Recognize call starts its own (the fields are shared).
  if (!per_target_budget) opt.deadline = Deadline(a.time_budget_ms);
  opt.swarms = a.swarms;
  opt.translation_range = a.translation_range;
  opt.max_reference_points = a.max_points;
  opt.max_target_points = std::min(a.target_points, a.max_points);
  opt.search_target_points = std::min(a.search_points, opt.max_target_points);
  opt.refine = a.refine == "icp";
  opt.multistart_step_deg = a.multistart_step;
  opt.view_margin = a.view_margin;
  opt.covering_rotations = a.covering;
  opt.device_loop = a.device_loop;
  using RefineOn = recognize::RecognizerOptions::RefineOn;
  opt.refine_on = a.refine_on == "host"     ? RefineOn::kHost
                  : a.refine_on == "device" ? RefineOn::kBackend
                                            : RefineOn::kAuto;
  opt.max_range = a.max_range;
  opt.threads = a.threads;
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
    if (!c.result.found)
      r.warnings.push_back(log::Printable(c.name) + ": no FPFH hypothesis found");
    r.timing.prepare += c.result.timing_ms.features;
    r.timing.search += c.result.timing_ms.consensus;
    r.timing.refine += c.result.timing_ms.icp;
    r.candidates.push_back(k);
  }
  return out;
}
#endif

// The multi-start runs an ICP from every swarm's best, from 3 (360 / step - 1) turns of the
// search's best and from the covering's best: a small step means millions of ICPs (case 34).
constexpr double kMaxIcpStarts = 10000;
void RequireIcpStarts(const RecognizeArgs& a) {
  if (a.refine != "icp" || !(a.multistart_step > 0)) return;
  const recognize::RecognizerOptions defaults;
  const double turns = 3.0 * std::max(0.0, std::floor(360.0 / a.multistart_step + 1e-9) - 1.0);
  const double starts =
      1.0 + a.swarms + turns + (a.covering > 0 ? std::min(a.covering, defaults.covering_keep) : 0);
  if (starts <= kMaxIcpStarts) return;
  const double fixed = starts - turns;
  const double least = 360.0 / (std::floor((kMaxIcpStarts - fixed) / 3.0) + 1.0);
  Fail(ExitCode::kUsage, "--multistart-step " + Num(a.multistart_step) + " with --swarms " +
                             std::to_string(a.swarms) + " would run " + Num(starts) +
                             " ICP starts per model: at most " + Num(kMaxIcpStarts) +
                             "; use a step of at least " + Num(std::ceil(least * 100) / 100) +
                             " degrees (0 = off)");
}

// detections[0] (the recognized object, with its margin and alternatives) and every candidate.
void AddCandidates(const recognize::RecognizeResult& r, nlohmann::ordered_json* json) {
  nlohmann::ordered_json& out = *json;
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
}

}  // namespace

void CheckRecognizeArgs(const RecognizeArgs& a) {
  RequireRange("--particles", a.particles, 4, 100000);
  RequireRange("--generations", a.generations, 1, 10000000);
  RequireRange("--swarms", a.swarms, 1, 4096);
  RequireRange("--time-budget-ms", a.time_budget_ms, 0.0, 1e10);
  RequireRange("--translation-range", a.translation_range, 1e-6, 1e3);
  RequireRange("--field-voxel", a.field_voxel, 0.0, 1.0);
  RequireRange("--field-samples", a.field_samples, 2, 1024);
  RequireRange("--max-range", a.max_range, 0.0, 1e12);
  RequireRange("--multistart-step", a.multistart_step, 0.0, 180.0);
  RequireRange("--view-margin", a.view_margin, 0.0, 10.0);
  RequireRange("--covering", a.covering, 0, 100000);
  RequireRange("--threads", a.threads, 0, 4096);
  RequireRange("--max-points", a.max_points, size_t(3), size_t(100000000));
  RequireRange("--search-points", a.search_points, size_t(3), size_t(100000000));
  RequireRange("--target-points", a.target_points, size_t(3), size_t(100000000));
  RequireSearchSize(a.particles, a.generations, a.swarms, a.time_budget_ms);
  RequireIcpStarts(a);
  if (a.refine != "icp" && a.refine != "none")
    Fail(ExitCode::kUsage, "--refine '" + a.refine + "' is unknown: expected icp or none");
  if (a.refine_on != "auto" && a.refine_on != "host" && a.refine_on != "device")
    Fail(ExitCode::kUsage,
         "--refine-on '" + a.refine_on + "' is unknown: expected auto, host or device");
  const bool fpfh = a.method == "fpfh" || a.method == "fpfh-prerejective";
  if (!fpfh) {  // reject a bad --method before loading anything, naming every method
    try {
      optim::ParseMethod(a.method);
    } catch (const Error&) {
      Fail(ExitCode::kUsage,
           "--method '" + a.method +
               "' is unknown: expected pso, pso-ring, de, fpfh or fpfh-prerejective");
    }
  }
  ParseBackend(a.backend);
  ParseStrategy(a.strategy);
#ifndef EVOREC_HAVE_BASELINE
  if (fpfh)
    Fail(ExitCode::kUnavailable,
         "--method " + a.method + " needs the PCL baseline, which this build lacks");
#endif
}

RecognizeSession::RecognizeSession(const RecognizeArgs& args, const io::ModelDatabase& db,
                                   bool per_target_budget)
    : args_(args), db_(db), per_target_budget_(per_target_budget) {
  if (args.method == "fpfh" || args.method == "fpfh-prerejective") return;
  const recognize::RecognizerOptions opt = EvolutionaryOptions(args, per_target_budget);
  SetRunDeadline(opt.deadline);  // polled by the field build and the CPU fitness too
  fitness::BackendOptions bopt;
  bopt.kind = ParseBackend(args.backend);
  bopt.strategy = ParseStrategy(args.strategy);
  bopt.field_voxel = float(args.field_voxel);
  bopt.field_samples = args.field_samples;
  bopt.threads = args.threads;
  std::string note;
  backend_ = fitness::CreateBackend(bopt, &note);
  if (!note.empty()) log::Info(note);
  recognizer_ = std::make_unique<recognize::Recognizer>(db, *backend_, opt);
}

RecognizeSession::~RecognizeSession() = default;

bool RecognizeSession::Batches() const { return recognizer_ && recognizer_->device_loop(); }

void RecognizeSession::SearchAhead(const std::vector<const Cloud*>& targets) {
  if (Batches()) recognizer_->SearchAhead(targets);
}

RecognizeRun RecognizeSession::Run(const Cloud& target, const std::string& name,
                                   const std::vector<std::string>& input_warnings,
                                   std::chrono::steady_clock::time_point t_start, double load_ms,
                                   bool generation_progress) {
  const RecognizeArgs& a = args_;
  const io::ModelDatabase& db = db_;
  const std::vector<std::string> geometry = CheckCloudGeometry(target, "target");
  Outcome o;
  if (recognizer_) {
    if (per_target_budget_) SetRunDeadline(Deadline(a.time_budget_ms));
    const bool progress = generation_progress && log::ProgressEnabled();
    o = {backend_->name(), backend_->device(), optim::MethodName(optim::ParseMethod(a.method)), {}};
    o.result = recognizer_->Recognize(target, [&](int g, double best) {
      if (progress)
        std::fprintf(stderr, "\rgeneration %d/%d  best fitness %.3e", g, a.generations, best);
    });
    if (progress) std::fprintf(stderr, "\n");
  } else {
#ifdef EVOREC_HAVE_BASELINE
    o = RunFpfh(a, db, target);
#endif
  }
  const recognize::RecognizeResult& r = o.result;
  if (r.candidates.empty()) Fail(ExitCode::kDataErr, "no model could be aligned to '" + name + "'");

  nlohmann::ordered_json out = ResultSkeleton("recognize", r.status, a.seed);
  out["backend"] = {{"name", o.backend},
                    {"device", o.device},
                    {"strategy", a.strategy},
                    {"device_loop", r.device_loop}};
  out["models"] = ModelsField(a.models);
  out["method"] = o.method;
  out["timing_ms"] = {{"load", load_ms},
                      {"prepare", r.timing.prepare},
                      {"search", r.timing.search},
                      {"refine", r.timing.refine},
                      {"total", MsSince(t_start)}};
  out["input"] = {
      {"points", target.size()}, {"dropped_nan", r.dropped.nan}, {"dropped_inf", r.dropped.inf}};
  out["search"] = {{"particles", a.particles},
                   {"generations", r.generations},
                   {"swarms", a.swarms},
                   {"evaluations", r.evaluations}};
  for (const auto& w : db.warnings) out["warnings"].push_back(w);
  for (const auto& w : input_warnings) out["warnings"].push_back(w);
  for (const auto& w : geometry) out["warnings"].push_back(w);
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
  AddCandidates(r, &out);
  return {o.backend, o.device, o.method, r, std::move(out)};
}

RecognizeRun RunRecognize(const RecognizeArgs& args, const io::ModelDatabase& db,
                          const Cloud& target, const std::vector<std::string>& input_warnings,
                          std::chrono::steady_clock::time_point t_start, double load_ms) {
  return RecognizeSession(args, db, false)
      .Run(target, args.target, input_warnings, t_start, load_ms);
}

void AddRecognizeOptions(CLI::App* app, RecognizeArgs* args) {
  app->add_option("--models", args->models,
                  "Model database folder (default with --bop-dataset: DIR/models)");
  app->add_option("--target", args->targets,
                  "Target cloud (PCD, PLY, XYZ; - for stdin); repeat it, or name a folder of "
                  "clouds, with --out for many targets in one run");
  app->add_option("--out", args->out,
                  "Throughput mode: one result per target in this folder (DIR/<name>.json), the "
                  "database loaded once; finished targets are skipped on a rerun");
  AddBopInputOptions(app, &args->bop_input);
  app->add_option("--bop", args->bop, "Also write the recognized object as a BOP CSV row");
  app->add_option("--bop-scene-id", args->scene_id, "scene_id of the BOP row (with --target)")
      ->capture_default_str();
  app->add_option("--bop-im-id", args->im_id, "im_id of the BOP row (with --target)")
      ->capture_default_str();
  app->add_option("--method", args->method,
                  "pso | pso-ring | de | fpfh (SAC-IA) | fpfh-prerejective (PCL's "
                  "SampleConsensusPrerejective)")
      ->capture_default_str();
  app->add_option("--backend", args->backend, "auto | cuda | opencl | cpu")->capture_default_str();
  app->add_option("--strategy", args->strategy, "field | exact")->capture_default_str();
  app->add_option("--particles", args->particles, "Population size")->capture_default_str();
  app->add_option("--generations", args->generations, "Generations")->capture_default_str();
  app->add_option("--swarms", args->swarms,
                  "Independent swarms per reference (restarts; 1 = the paper)")
      ->capture_default_str();
  app->add_option("--time-budget-ms", args->time_budget_ms, "Wall-clock budget (0 = none)");
  app->add_option("--translation-range", args->translation_range,
                  "Translation search box ± around the target centroid (m)")
      ->capture_default_str();
  app->add_option("--field-voxel", args->field_voxel, "Distance-field voxel (m, 0 = default)");
  app->add_option("--field-samples", args->field_samples,
                  "With --field-voxel 0: distance-field samples along each model's longest side")
      ->capture_default_str();
  app->add_option("--max-points", args->max_points, "Subsample clouds above this many points")
      ->capture_default_str();
  app->add_option("--search-points", args->search_points,
                  "Target points the search evaluates (ranking and ICP use --target-points)")
      ->capture_default_str();
  app->add_option("--target-points", args->target_points,
                  "Target points the exact ranking, ICP and view check use (at most --max-points)")
      ->capture_default_str();
  app->add_option("--max-range", args->max_range,
                  "Drop target points this far (m) from its median (0 = 10 model diameters)");
  app->add_option("--seed", args->seed, "Random seed (0 .. 2^64 - 1)")
      ->capture_default_str()
      ->check(SeedCheck());
  app->add_option("--refine", args->refine, "icp | none")->capture_default_str();
  app->add_option(
         "--multistart-step", args->multistart_step,
         "With --refine icp: ICP every reference from its swarms' bests and from turns about "
         "its principal axes by multiples of this (degrees; 0 = off)")
      ->capture_default_str();
  app->add_option("--covering", args->covering,
                  "With the multi-start: also ICP from this many rotations spread over all "
                  "orientations, each placed on the visible part of the target (0 = off)")
      ->capture_default_str();
  app->add_option("--view-margin", args->view_margin,
                  "With --refine icp: among poses within this relative fitness margin of the best, "
                  "prefer the one that leaves the least of the model unexplained where the view "
                  "shows the object (0 = off: the lowest fitness wins)")
      ->capture_default_str();
  app->add_option("--threads", args->threads,
                  "CPU threads (0 = all cores); a seeded run gives the same result with any count")
      ->capture_default_str();
  app->add_flag(
      "--device-loop", args->device_loop,
      "Run the whole search on the GPU/OpenCL device (no host round trip per generation)");
  app->add_option("--refine-on", args->refine_on,
                  "Where the multi-start's grid ICP runs: auto (the host's cores until the GPU "
                  "path is checked on a card), host, or device (the backend's device, whatever it "
                  "is)")
      ->capture_default_str();
  app->add_option("--json", args->json, "Write the result JSON here instead of stdout");
  app->add_option("--save-aligned", args->save_aligned, "Write the posed winning model here");
}

}  // namespace evorec::cli
