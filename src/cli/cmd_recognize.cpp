// `evorec recognize`: which model is the target, and in which pose (the paper's recognizer).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "cli/bop_input.h"
#include "cli/cloud_checks.h"
#include "cli/command.h"
#include "cli/options.h"
#include "cli/recognize_run.h"
#include "cli/result_json.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "eval/bop.h"
#include "io/atomic_file.h"
#include "io/cloud_io.h"
#include "io/model_db.h"
#include "io/output_plan.h"
#include "optim/optimizer.h"

namespace evorec::cli {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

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
  Fail(ExitCode::kUsage,
       "--multistart-step " + Num(a.multistart_step) + " with --swarms " + std::to_string(a.swarms) +
           " would run " + Num(starts) + " ICP starts per model: at most " + Num(kMaxIcpStarts) +
           "; use a step of at least " + Num(std::ceil(least * 100) / 100) + " degrees (0 = off)");
}

}  // namespace

void CheckRecognizeArgs(const RecognizeArgs& a) {
  RequireRange("--particles", a.particles, 4, 100000);
  RequireRange("--generations", a.generations, 1, 10000000);
  RequireRange("--swarms", a.swarms, 1, 4096);
  RequireRange("--time-budget-ms", a.time_budget_ms, 0.0, 1e10);
  RequireRange("--translation-range", a.translation_range, 1e-6, 1e3);
  RequireRange("--field-voxel", a.field_voxel, 0.0, 1.0);
  RequireRange("--max-range", a.max_range, 0.0, 1e12);
  RequireRange("--multistart-step", a.multistart_step, 0.0, 180.0);
  RequireRange("--view-margin", a.view_margin, 0.0, 10.0);
  RequireRange("--covering", a.covering, 0, 100000);
  RequireRange("--max-points", a.max_points, size_t(3), size_t(100000000));
  RequireRange("--search-points", a.search_points, size_t(3), size_t(100000000));
  RequireSearchSize(a.particles, a.generations, a.swarms, a.time_budget_ms);
  RequireIcpStarts(a);
  if (a.refine != "icp" && a.refine != "none")
    Fail(ExitCode::kUsage, "--refine '" + a.refine + "' is unknown: expected icp or none");
  if (!a.fpfh()) {  // reject a bad --method before loading anything, naming every method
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
  if (a.fpfh())
    Fail(ExitCode::kUnavailable,
         "--method " + a.method + " needs the PCL baseline, which this build lacks");
#endif
}

namespace {

int Run(RecognizeArgs a) {
  const auto t_start = std::chrono::steady_clock::now();
  if (ThroughputMode(a)) {
    CheckRecognizeArgs(a);
    return RecognizeMany(a);
  }
  std::string target = a.targets.empty() ? "" : a.targets.front();
  CheckSceneSource(a.bop_input, target, &a.models, "--target");
  const bool from_bop = !a.bop_input.dataset.empty();
  if (from_bop) {
    a.scene_id = a.bop_input.scene_id;
    a.im_id = a.bop_input.im_id;
    target = io::BopSceneDir(FrameId(a.bop_input));  // for messages
  }
  CheckRecognizeArgs(a);

  // Every output checked before anything is loaded: a bad --json fails now, not after the search.
  std::vector<std::string> inputs = io::ModelDatabaseFiles(a.models);
  if (from_bop) {
    for (const std::string& f : io::BopFrameFiles(FrameId(a.bop_input))) inputs.push_back(f);
  } else {
    inputs.push_back(target);
  }
  io::CheckOutputPlan({{"--json", a.json.empty() ? "-" : a.json},
                       {"--save-aligned", a.save_aligned, io::OutputKind::kCloud},
                       {"--bop", a.bop}},
                      inputs);

  const io::ModelDatabase db = io::LoadModelDatabase(a.models);
  io::FileInfo info;
  io::BopFrame frame;
  if (from_bop) {
    frame = io::ReadBopFrame(FrameId(a.bop_input));
    info.warnings = frame.warnings;
  }
  const Cloud cloud = from_bop ? std::move(frame.cloud) : io::ReadCloud(target, &info);
  const std::vector<std::string> geometry = CheckCloudGeometry(cloud, "target");
  const double load_ms = MsSince(t_start);
  const Outcome o = TargetRunner(a, db, false).Run(cloud);
  const recognize::RecognizeResult& r = o.result;
  if (r.candidates.empty())
    Fail(ExitCode::kDataErr, "no model could be aligned to '" + target + "'");

  TargetContext context{db.warnings, load_ms, 0, nullptr};
  context.warnings.insert(context.warnings.end(), info.warnings.begin(), info.warnings.end());
  context.warnings.insert(context.warnings.end(), geometry.begin(), geometry.end());
  if (from_bop)
    context.bop_input = {{"dataset", a.bop_input.dataset}, {"split", a.bop_input.split},
                         {"scene_id", a.scene_id}, {"im_id", a.im_id}, {"depth", frame.depth_path}};
  context.total_ms = MsSince(t_start);
  nlohmann::ordered_json out = RecognizeJson(a, o, cloud, context);
  for (const auto& w : out["warnings"]) log::Warn(w.get<std::string>());

  if (r.status == optim::Status::kInterrupted || Interrupted()) {
    log::Warn("interrupted: no output files written");
    return int(ExitCode::kInterrupted);
  }
  const recognize::Candidate& best = r.candidates.front();
  log::Info(RecognizeSummary(o, MsSince(t_start)));
  if (!a.save_aligned.empty()) {
    const io::Model& m = db.models[size_t(best.model_index)];
    std::vector<Eigen::Vector3d> posed(m.cloud.size());  // in double: far scenes stay exact
    for (size_t i = 0; i < m.cloud.size(); ++i) posed[i] = best.pose * Absolute(m.cloud, i);
    io::WriteCloud(a.save_aligned, FromAbsolute(posed));
  }
  if (!a.bop.empty()) {  // one row: the recognized object (BOP's obj_id when the database has it)
    const io::Model& m = db.models[size_t(best.model_index)];
    const eval::BopRow row{a.scene_id, a.im_id, m.bop_obj_id > 0 ? m.bop_obj_id : best.model_index + 1,
                           best.score, best.pose, out["timing_ms"]["total"].get<double>() / 1000.0};
    io::WriteFileAtomic(a.bop, eval::BopCsv({row}), true, inputs);
  }
  EmitResult(out, a.json, inputs);
  return 0;
}

}  // namespace

Command AddRecognizeCommand(CLI::App& root) {
  auto args = std::make_shared<RecognizeArgs>();
  CLI::App* app = root.add_subcommand("recognize", "Recognize a single object and its pose");
  app->add_option("--models", args->models, "Model database folder (default with --bop-dataset: DIR/models)");
  app->add_option("--target", args->targets,
                  "Target cloud (PCD, PLY, XYZ; - for stdin); repeat it, or name a folder of "
                  "clouds, with --out for many targets in one run");
  app->add_option("--out", args->out,
                  "Throughput mode: one result per target in this folder (DIR/<name>.json), the "
                  "database loaded once; finished targets are skipped on a rerun");
  AddBopInputOptions(app, &args->bop_input);
  app->add_option("--bop", args->bop, "Also write the recognized object as a BOP CSV row");
  app->add_option("--bop-scene-id", args->scene_id, "scene_id of the BOP row (with --target)")->capture_default_str();
  app->add_option("--bop-im-id", args->im_id, "im_id of the BOP row (with --target)")->capture_default_str();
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
  app->add_option("--max-points", args->max_points, "Subsample clouds above this many points")
      ->capture_default_str();
  app->add_option("--search-points", args->search_points,
                  "Target points the search evaluates (ranking and ICP use --max-points)")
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
  app->add_flag(
      "--device-loop", args->device_loop,
      "Run the whole search on the GPU/OpenCL device (no host round trip per generation)");
  app->add_option("--json", args->json, "Write the result JSON here instead of stdout");
  app->add_option("--save-aligned", args->save_aligned, "Write the posed winning model here");
  app->footer(
      "Examples:\n"
      "  evorec recognize --models scenes/models --target scenes/target.pcd\n"
      "  evorec recognize --models db --target scan.ply --method de --swarms 4 --json out.json\n"
      "  evorec recognize --models db --target scans/ --out results/");
  return {app, [args] { return Run(*args); }};
}

}  // namespace evorec::cli
