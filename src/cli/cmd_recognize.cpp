// `evorec recognize`: which model is the target, and in which pose (the paper's recognizer).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "cli/command.h"
#include "cli/options.h"
#include "cli/result_json.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "io/atomic_file.h"
#include "io/cloud_io.h"
#include "io/model_db.h"
#include "optim/optimizer.h"
#include "recognize/recognizer.h"

namespace evorec::cli {
namespace {

struct RecognizeArgs {
  std::string models, target, method = "pso", backend = "auto", strategy = "field";
  std::string refine = "icp", json, save_aligned;
  int particles = 24, generations = 90, swarms = 1;
  double time_budget_ms = 0, translation_range = 0.1, field_voxel = 0;
  uint64_t seed = 1;
  size_t max_points = 4000, search_points = 1000;
};

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string StatusName(optim::Status s) {
  switch (s) {
    case optim::Status::kTimeout: return "timeout";
    case optim::Status::kInterrupted: return "interrupted";
    default: return "ok";
  }
}

int Run(const RecognizeArgs& a) {
  const auto t_start = std::chrono::steady_clock::now();
  recognize::RecognizerOptions opt;
  if (a.method == "fpfh")
    Fail(ExitCode::kUnavailable, "--method fpfh needs the PCL baseline, which this build lacks");
  opt.search = optim::Params::Defaults(optim::ParseMethod(a.method));
  RequireRange("--particles", a.particles, 4, 100000);
  RequireRange("--generations", a.generations, 1, 10000000);
  RequireRange("--swarms", a.swarms, 1, 4096);
  RequireRange("--time-budget-ms", a.time_budget_ms, 0.0, 1e10);
  RequireRange("--translation-range", a.translation_range, 1e-6, 1e3);
  RequireRange("--field-voxel", a.field_voxel, 0.0, 1.0);
  RequireRange("--max-points", a.max_points, size_t(3), size_t(100000000));
  RequireRange("--search-points", a.search_points, size_t(3), size_t(100000000));
  if (a.refine != "icp" && a.refine != "none")
    Fail(ExitCode::kUsage, "--refine '" + a.refine + "' is unknown: expected icp or none");
  opt.search.population = a.particles;
  opt.search.generations = a.generations;
  opt.search.seed = a.seed;
  opt.search.time_budget_ms = a.time_budget_ms;
  opt.swarms = a.swarms;
  opt.translation_range = a.translation_range;
  opt.max_target_points = opt.max_reference_points = a.max_points;
  opt.search_target_points = std::min(a.search_points, a.max_points);
  opt.refine = a.refine == "icp";
  fitness::BackendOptions bopt;
  bopt.kind = ParseBackend(a.backend);
  bopt.strategy = ParseStrategy(a.strategy);
  bopt.field_voxel = float(a.field_voxel);

  const io::ModelDatabase db = io::LoadModelDatabase(a.models);
  io::FileInfo info;
  const Cloud target = io::ReadCloud(a.target, &info);
  const double load_ms = MsSince(t_start);

  std::string note;
  std::unique_ptr<fitness::Backend> backend = fitness::CreateBackend(bopt, &note);
  if (!note.empty()) log::Info(note);
  recognize::Recognizer recognizer(db, *backend, opt);
  const bool progress = log::ProgressEnabled();
  const recognize::RecognizeResult r =
      recognizer.Recognize(target, [&](int g, double best) {
        if (progress) std::fprintf(stderr, "\rgeneration %d/%d  best fitness %.3e", g, a.generations, best);
      });
  if (progress) std::fprintf(stderr, "\n");

  nlohmann::ordered_json out = ResultSkeleton("recognize", StatusName(r.status), a.seed);
  out["backend"] = {{"name", backend->name()}, {"device", backend->device()},
                    {"strategy", a.strategy}};
  out["method"] = optim::MethodName(opt.search.method);
  out["timing_ms"] = {{"load", load_ms},
                      {"prepare", r.timing.prepare},
                      {"search", r.timing.search},
                      {"refine", r.timing.refine},
                      {"total", MsSince(t_start)}};
  out["input"] = {{"points", target.size()},
                  {"dropped_nan", r.dropped.nan},
                  {"dropped_inf", r.dropped.inf}};
  out["search"] = {{"particles", a.particles}, {"generations", r.generations},
                   {"swarms", a.swarms}, {"evaluations", r.evaluations}};
  for (const auto& w : db.warnings) out["warnings"].push_back(w);
  for (const auto& w : r.warnings) out["warnings"].push_back(w);
  if (r.dropped.nan + r.dropped.inf > 0)
    out["warnings"].push_back("dropped " + std::to_string(r.dropped.nan + r.dropped.inf) +
                              " non-finite target points");
  for (size_t i = 0; i < r.candidates.size(); ++i) {
    const recognize::Candidate& c = r.candidates[i];
    nlohmann::ordered_json j = PoseJson(c.pose);
    j["model"] = c.model;
    j["fitness"] = c.fitness;
    j["rmse"] = c.rmse;
    j["score"] = c.score;
    j["refined"] = c.refined;
    if (i == 0) {
      nlohmann::ordered_json d = j;
      d["margin"] = r.margin();
      if (r.candidates.size() > 1) d["runner_up"] = r.candidates[1].model;
      out["detections"].push_back(d);
    }
    out["candidates"].push_back(j);
  }
  for (const auto& w : out["warnings"]) log::Warn(w.get<std::string>());

  if (r.status == optim::Status::kInterrupted || Interrupted()) {
    log::Warn("interrupted: no output files written");
    return int(ExitCode::kInterrupted);
  }
  const recognize::Candidate& best = r.candidates.front();
  std::ostringstream summary;
  summary << "recognized " << best.model << " (fitness " << best.fitness << " m^2, rmse "
          << best.rmse * 1000 << " mm, margin " << r.margin() << ") in " << MsSince(t_start)
          << " ms on " << backend->name();
  log::Info(summary.str());
  const std::vector<std::string> inputs = {a.target, a.models};
  if (!a.save_aligned.empty()) {
    const io::Model& m = db.models[size_t(best.model_index)];
    Cloud aligned;
    for (const Point& p : m.cloud.points)
      aligned.points.push_back((best.pose * p.cast<double>()).cast<float>());
    for (const auto& in : inputs)
      if (io::SameFile(in, a.save_aligned))
        Fail(ExitCode::kCantCreate, "--save-aligned '" + a.save_aligned + "' is an input file");
    io::WriteCloud(a.save_aligned, aligned);
  }
  EmitResult(out, a.json, inputs);
  return 0;
}

}  // namespace

Command AddRecognizeCommand(CLI::App& root) {
  auto args = std::make_shared<RecognizeArgs>();
  CLI::App* app = root.add_subcommand("recognize", "Recognize a single object and its pose");
  app->add_option("--models", args->models, "Model database folder")->required();
  app->add_option("--target", args->target, "Target cloud (PCD, PLY, XYZ; - for stdin)")->required();
  app->add_option("--method", args->method, "pso | pso-ring | de | fpfh")->capture_default_str();
  app->add_option("--backend", args->backend, "auto | cuda | opencl | cpu")->capture_default_str();
  app->add_option("--strategy", args->strategy, "field | exact")->capture_default_str();
  app->add_option("--particles", args->particles, "Population size")->capture_default_str();
  app->add_option("--generations", args->generations, "Generations")->capture_default_str();
  app->add_option("--swarms", args->swarms, "Independent swarms per reference (restarts)")
      ->capture_default_str();
  app->add_option("--time-budget-ms", args->time_budget_ms, "Wall-clock budget (0 = none)");
  app->add_option("--translation-range", args->translation_range,
                  "Translation search box ± around the target centroid (m)")
      ->capture_default_str();
  app->add_option("--field-voxel", args->field_voxel, "Distance-field voxel (m, 0 = default)");
  app->add_option("--max-points", args->max_points, "Subsample clouds above this many points")
      ->capture_default_str();
  app->add_option("--search-points", args->search_points,
                  "Target points the search evaluates (ranking and ICP use --max-points)")
      ->capture_default_str();
  app->add_option("--seed", args->seed, "Random seed")->capture_default_str();
  app->add_option("--refine", args->refine, "icp | none")->capture_default_str();
  app->add_option("--json", args->json, "Write the result JSON here instead of stdout");
  app->add_option("--save-aligned", args->save_aligned, "Write the posed winning model here");
  app->footer(
      "Examples:\n"
      "  evorec recognize --models scenes/models --target scenes/target.pcd\n"
      "  evorec recognize --models db --target scan.ply --method de --swarms 4 --json out.json");
  return {app, [args] { return Run(*args); }};
}

}  // namespace evorec::cli
