// `evorec detect`: every known object, every instance, in a cluttered scan (src/detect).
#include <chrono>
#include <cstdio>
#include <sstream>

#include "cli/bop_input.h"
#include "cli/cloud_checks.h"
#include "cli/command.h"
#include "cli/options.h"
#include "cli/result_json.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "detect/detector.h"
#include "detect/labels.h"
#include "eval/bop.h"
#ifdef EVOREC_HAVE_FPFH_DETECT
#include "baseline/fpfh_detect.h"
#endif
#include "io/atomic_file.h"
#include "io/cloud_io.h"
#include "io/model_db.h"
#include "io/output_plan.h"

namespace evorec::cli {
namespace {

// The swarms and FPFH's hypotheses together where the PCL baseline is built: on the held-out
// piles 71 % recall at 81 % strict precision against the swarms' 64 % / 80 %, and the 48
// clutter scenes and the Kinect milk scene no worse (docs/results/detect-piles.md).
#ifdef EVOREC_HAVE_FPFH_DETECT
constexpr const char* kDefaultMethod = "both";
#else
constexpr const char* kDefaultMethod = "pso";
#endif

struct DetectArgs {
  std::string models, scene, backend = "auto", strategy = "field", method = kDefaultMethod;
  std::string json, bop, save_labels, crop, viewpoint;
  int max_instances = 0, particles = 0, generations = -1, swarms = 0, rounds = 0;
  double min_score = -1, voxel = 0, max_range = 0, time_budget_ms = 0, tau = 0, field_voxel = 0;
  uint64_t seed = 1;
  bool remove_plane = false, sor = false, fail_if_none = false, device_loop = false;
  bool compete = detect::CompeteOptions{}.enabled;
  int scene_id = 0, im_id = 0;
  BopInputArgs bop_input;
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

// BOP's obj_id: the id models_info.json gives, else the model's place in the database (1..n).
std::string BopCsv(const detect::DetectResult& r, const io::ModelDatabase& db, int scene_id,
                   int im_id) {
  std::vector<eval::BopRow> rows;
  for (const detect::Detection& d : r.detections) {
    const io::Model& m = db.models[size_t(d.model_index)];
    rows.push_back({scene_id, im_id, m.bop_obj_id > 0 ? m.bop_obj_id : d.model_index + 1, d.score,
                    d.pose, r.timing.total / 1000.0});
  }
  return eval::BopCsv(rows);
}

int Run(DetectArgs a, const CLI::App& app) {
  const auto t_start = std::chrono::steady_clock::now();
  CheckSceneSource(a.bop_input, a.scene, &a.models);
  const bool from_bop = !a.bop_input.dataset.empty();
  if (from_bop) {
    a.scene_id = a.bop_input.scene_id;
    a.im_id = a.bop_input.im_id;
  }
  detect::DetectOptions opt;
  // --method fpfh: FPFH + geometric consistency grouping make the hypotheses instead of the
  // swarms; --method both: the swarms' (PSO) and FPFH's hypotheses each round. ICP,
  // verification and selection are the same.
  const bool both = a.method == "both";
  const bool fpfh = a.method == "fpfh" || both;
  opt.propose.search.method = fpfh ? optim::Method::kPsoGlobal : optim::ParseMethod(a.method);
  if (fpfh) {
#ifdef EVOREC_HAVE_FPFH_DETECT
    opt.propose.generator = baseline::MakeFpfhGcGenerator();
    opt.propose.generator_name = "fpfh-gc";
    if (both) opt.propose.generator_mode = detect::GeneratorMode::kUnion;
#else
    Fail(ExitCode::kUnavailable,
         "--method " + a.method + " needs the PCL baseline, which this build lacks");
#endif
  }
  opt.propose.search = optim::Params::Defaults(opt.propose.search.method);
  const optim::Params base = detect::ProposeOptions::DefaultSearch();
  opt.propose.search.population = base.population;
  opt.propose.search.generations = base.generations;
  opt.propose.search.stagnation_generations = base.stagnation_generations;
  if (app.count("--particles")) opt.propose.search.population = a.particles;
  opt.propose.device_loop = a.device_loop;
  opt.compete.enabled = a.compete;
  if (app.count("--generations")) opt.propose.search.generations = a.generations;
  if (app.count("--swarms")) opt.propose.swarms_per_seed = a.swarms;
  if (app.count("--rounds")) opt.select.max_rounds = a.rounds;
  if (app.count("--min-score")) opt.verify.min_score = a.min_score;
  if (app.count("--voxel")) {
    if (!(a.voxel > 0) || !std::isfinite(a.voxel))
      Fail(ExitCode::kUsage, "--voxel " + Num(a.voxel) + " is invalid: expected metres > 0");
    opt.scene.voxel = a.voxel;
  }
  if (app.count("--max-range")) {
    if (!(a.max_range > 0) || !std::isfinite(a.max_range))
      Fail(ExitCode::kUsage, "--max-range " + Num(a.max_range) + " is invalid: expected metres > 0");
    opt.scene.max_range = a.max_range;
  }
  if (app.count("--tau")) {
    if (!(a.tau > 0) || !std::isfinite(a.tau))
      Fail(ExitCode::kUsage, "--tau " + Num(a.tau) + " is invalid: expected metres > 0");
    opt.tau = a.tau;
  }
  RequireRange("--field-voxel", a.field_voxel, 0.0, 1.0);
  RequireRange("--time-budget-ms", a.time_budget_ms, 0.0, 1e10);
  if (a.max_instances < 0)
    Fail(ExitCode::kUsage, "--max-instances " + std::to_string(a.max_instances) + " is invalid: expected >= 0 (0 = no limit)");
  opt.select.max_instances = a.max_instances;
  opt.time_budget_ms = a.time_budget_ms;
  opt.scene.remove_plane = a.remove_plane;
  opt.scene.sor = a.sor;
  opt.seed = a.seed;
  if (!a.crop.empty()) {
    const auto v = ParseNumbers("--crop", a.crop, 6);
    Bounds b;
    b.min = {v[0], v[1], v[2]};
    b.max = {v[3], v[4], v[5]};
    if ((b.min.array() > b.max.array()).any())
      Fail(ExitCode::kUsage, "--crop '" + a.crop + "': expected xmin ymin zmin xmax ymax zmax with min <= max");
    opt.scene.crop = b;
  }
  if (!a.viewpoint.empty()) {
    const auto v = ParseNumbers("--viewpoint", a.viewpoint, 3);
    opt.scene.viewpoint = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  detect::ValidateOptions(opt);
  RequireSearchSize(opt.propose.search.population, opt.propose.search.generations,
                    opt.propose.swarms_per_seed,
                    opt.time_budget_ms, "--swarms (per model and seed position)");
  fitness::BackendOptions bopt;
  bopt.kind = ParseBackend(a.backend);
  bopt.strategy = ParseStrategy(a.strategy);
  bopt.field_voxel = float(a.field_voxel);
  // Every output checked before anything is loaded: a bad --bop fails now, not after the search.
  std::vector<std::string> inputs = io::ModelDatabaseFiles(a.models);
  if (from_bop) {
    for (const std::string& f : io::BopFrameFiles(FrameId(a.bop_input))) inputs.push_back(f);
  } else {
    inputs.push_back(a.scene);
  }
  io::CheckOutputPlan({{"--json", a.json.empty() ? "-" : a.json},
                       {"--bop", a.bop},
                       {"--save-labels", a.save_labels, io::OutputKind::kPly}},
                      inputs);

  const io::ModelDatabase db = io::LoadModelDatabase(a.models);
  io::FileInfo info;
  io::BopFrame frame;
  if (from_bop) {
    frame = io::ReadBopFrame(FrameId(a.bop_input));
    info.warnings = frame.warnings;
  }
  const Cloud scene = from_bop ? std::move(frame.cloud) : io::ReadCloud(a.scene, &info);
  const std::vector<std::string> geometry = CheckCloudGeometry(scene, "scene");
  const double load_ms = MsSince(t_start);
  if (Interrupted()) {
    log::Warn("interrupted: no output files written");
    return int(ExitCode::kInterrupted);
  }
  std::string note;
  std::unique_ptr<fitness::Backend> backend = fitness::CreateBackend(bopt, &note);
  if (!note.empty()) log::Info(note);

  const bool progress = log::ProgressEnabled();
  const detect::DetectResult r = detect::Detect(db, scene, opt, *backend, [&](int round, int g, double best) {
    if (progress) std::fprintf(stderr, "\rround %d generation %d  best %.3f", round + 1, g, best);
  });
  if (progress) std::fprintf(stderr, "\n");
  if (r.status == optim::Status::kInterrupted || Interrupted()) {
    log::Warn("interrupted: no output files written");
    return int(ExitCode::kInterrupted);
  }

  nlohmann::json out = ResultSkeleton("detect", StatusName(r.status), a.seed);
  out["backend"] = {{"name", backend->name()}, {"device", backend->device()}, {"strategy", a.strategy}};
  out["models"] = ModelsField(a.models);
  out["method"] =
      both   ? optim::MethodName(opt.propose.search.method) + "+" + opt.propose.generator_name
      : fpfh ? opt.propose.generator_name
             : optim::MethodName(opt.propose.search.method);
  out["timing_ms"] = {{"load", load_ms},          {"prepare", r.timing.prepare},
                      {"search", r.timing.search}, {"refine", r.timing.refine},
                      {"total", MsSince(t_start)}};
  out["input"] = {{"points", scene.size()}, {"dropped_nan", r.dropped.nan}, {"dropped_inf", r.dropped.inf}};
  if (from_bop)
    out["input"]["bop"] = {{"dataset", a.bop_input.dataset}, {"split", a.bop_input.split},
                           {"scene_id", a.scene_id}, {"im_id", a.im_id}, {"depth", frame.depth_path}};
  out["search"] = {{"particles", opt.propose.search.population}, {"generations", opt.propose.search.generations},
                   {"swarms", r.swarms}, {"rounds", r.rounds}, {"evaluations", r.evaluations},
                   {"tau", r.tau}, {"sensor_known", r.sensor_known}, {"scene_points", r.scene.size()}};
  auto detection_json = [](const detect::Detection& d) {
    nlohmann::json j = {{"model", d.model}, {"score", d.score}, {"fitness", d.fitness},
                        {"inlier_fraction", d.inlier_fraction}, {"rmse", d.rmse}};
    j.update(PoseJson(d.pose));
    j["free_space_points"] = d.free_space;
    j["clutter_fraction"] = d.clutter_fraction;
    j["scene_points"] = d.scene_points.size();
    return j;
  };
  for (const auto& d : r.detections) out["detections"].push_back(detection_json(d));
  for (const auto& d : r.candidates) out["candidates"].push_back(detection_json(d));
  for (const auto& w : db.warnings) out["warnings"].push_back(w);
  for (const auto& w : info.warnings) out["warnings"].push_back(w);
  for (const auto& w : geometry) out["warnings"].push_back(w);
  for (const auto& w : r.warnings) out["warnings"].push_back(w);
  for (const auto& w : out["warnings"]) log::Warn(w.get<std::string>());

  std::ostringstream summary;
  summary << "detected " << r.detections.size() << " instance(s) in " << MsSince(t_start) << " ms on "
          << backend->name();
  for (const auto& d : r.detections) summary << "\n  " << log::Printable(d.model) << " score " << d.score;
  log::Info(summary.str());
  if (!a.save_labels.empty()) io::WriteFileAtomic(a.save_labels, detect::LabelsPly(r, db), true, inputs);
  if (!a.bop.empty()) io::WriteFileAtomic(a.bop, BopCsv(r, db, a.scene_id, a.im_id), true, inputs);
  EmitResult(out, a.json, inputs);
  if (a.fail_if_none && r.detections.empty()) return int(ExitCode::kNoneFound);
  return 0;
}

}  // namespace

Command AddDetectCommand(CLI::App& root) {
  auto args = std::make_shared<DetectArgs>();
  CLI::App* app = root.add_subcommand("detect", "Find every known object, every instance, in a cluttered scan");
  app->add_option("--models", args->models, "Model database folder (default with --bop-dataset: DIR/models)");
  app->add_option("--scene", args->scene, "Scene cloud (PCD, PLY, XYZ; - for stdin)");
  AddBopInputOptions(app, &args->bop_input);
  app->add_option("--backend", args->backend, "auto | cuda | opencl | cpu")->capture_default_str();
  app->add_option("--strategy", args->strategy, "field | exact")->capture_default_str();
  app->add_option("--method", args->method,
                  "pso | pso-ring | de | fpfh (FPFH + geometric consistency, PCL) | both (PSO "
                  "swarms and FPFH hypotheses each round; the default where PCL is built)")
      ->capture_default_str();
  app->add_option("--max-instances", args->max_instances, "At most this many detections (0 = no limit)");
  app->add_option("--min-score", args->min_score, "Accept hypotheses scoring at least this, in [0, 1] (default 0.7)");
  app->add_option("--seed", args->seed, "Random seed (0 .. 2^64 - 1)")->capture_default_str()->check(SeedCheck());
  app->add_option("--json", args->json, "Write the result JSON here instead of stdout");
  app->add_option("--bop", args->bop, "Also write the detections as a BOP CSV");
  app->add_option("--bop-scene-id", args->scene_id, "scene_id of the BOP rows (with --scene)")->capture_default_str();
  app->add_option("--bop-im-id", args->im_id, "im_id of the BOP rows (with --scene)")->capture_default_str();
  app->add_option("--save-labels", args->save_labels, "PLY: scene coloured by detection, posed models overlaid");
  app->add_flag("--remove-plane", args->remove_plane, "Remove the dominant (support) plane first (RANSAC)");
  app->add_option("--crop", args->crop, "Keep only \"xmin ymin zmin xmax ymax zmax\" (m)");
  app->add_option("--voxel", args->voxel, "Voxel-grid downsample the scene (m)");
  app->add_flag("--sor", args->sor, "Statistical outlier removal on the scene");
  app->add_option("--max-range", args->max_range, "Drop scene points farther than this from the viewpoint (m)");
  app->add_option("--viewpoint", args->viewpoint, "Sensor position \"x y z\" (default: the cloud's, else the origin)");
  app->add_option("--tau", args->tau, "Robust truncation distance (m; default from the models' size)");
  app->add_option("--particles", args->particles, "Particles per swarm");
  app->add_option("--generations", args->generations, "Generations per swarm");
  app->add_option("--swarms", args->swarms, "Swarms per (model, seed position)");
  app->add_option("--rounds", args->rounds, "Explain-away rounds");
  app->add_option("--field-voxel", args->field_voxel, "Distance-field voxel (m, 0 = default)");
  app->add_option("--time-budget-ms", args->time_budget_ms, "Wall-clock budget (0 = none; best so far, status timeout)");
  app->add_flag("--fail-if-none", args->fail_if_none, "Exit 1 when nothing is detected");
  app->add_flag("--compete,!--no-compete", args->compete,
                "After the rounds, propose each detection's region again with every model and keep what explains it best")
      ->capture_default_str();
  app->add_flag("--device-loop", args->device_loop,
                "On a GPU backend, run the swarms on the device loop (opt-in: its kernels are checked on a GPU, the whole detector not yet)");
  app->footer(
      "Examples:\n"
      "  evorec detect --models scenes/models --scene scan.pcd --remove-plane\n"
      "  evorec detect --models db --scene scan.ply --voxel 0.003 --max-instances 10 --json out.json\n"
      "  evorec detect --models db --scene scan.pcd --save-labels labels.ply --bop result.csv\n"
      "  evorec detect --bop-dataset tyol --split test --scene-id 2 --im-id 0 --bop r.csv");
  CLI::App* self = app;
  return {app, [args, self] { return Run(*args, *self); }};
}

}  // namespace evorec::cli
