// `detect` without its files (detect_run.h): the options, their checks, the run, the JSON.
#include "cli/detect_run.h"

#include <cmath>
#include <cstdio>

#include "cli/cloud_checks.h"
#include "cli/options.h"
#include "cli/result_json.h"
#include "core/deadline.h"
#include "core/log.h"
#ifdef EVOREC_HAVE_FPFH_DETECT
#include "baseline/fpfh_detect.h"
#endif

namespace evorec::cli {
namespace {

nlohmann::json DetectionJson(const detect::Detection& d) {
  nlohmann::json j = {{"model", d.model},
                      {"score", d.score},
                      {"fitness", d.fitness},
                      {"inlier_fraction", d.inlier_fraction},
                      {"rmse", d.rmse}};
  j.update(PoseJson(d.pose));
  j["free_space_points"] = d.free_space;
  j["clutter_fraction"] = d.clutter_fraction;
  j["scene_points"] = d.scene_points.size();
  return j;
}

// Verification's terms (detect::VerifyOptions; the help shows the detector's defaults).
void AddVerifyOptions(CLI::App* app, DetectArgs* args) {
  const detect::VerifyOptions d;
  app->add_option("--max-clutter", args->max_clutter,
                  "Reject hypotheses whose unexplained nearby scene points exceed this fraction of "
                  "the explained ones (default " +
                      Num(d.max_clutter_fraction) + ")");
  app->add_option("--continuation-angle", args->continuation_angle,
                  "Clutter only where the scene continues the explained surface: normals within "
                  "this many degrees (0 = every unexplained nearby point; default " +
                      Num(d.continuation_angle) + ")");
  app->add_option("--continuation-tol", args->continuation_tol,
                  "... and within this many tau of its tangent plane (default " +
                      Num(d.continuation_tol_tau) + ")");
  app->add_option("--veil-incidence", args->veil_incidence,
                  "With --continuation-angle, scene points seen at more than this incidence "
                  "(degrees) are never clutter (default " +
                      Num(d.veil_incidence) + ")");
  app->add_option("--unobserved-incidence", args->unobserved_incidence,
                  "Model points seen at more than this incidence (degrees) with no return around "
                  "them are not expected (90 = off; default " +
                      Num(d.unobserved_incidence) + ")");
}

}  // namespace

DetectSetup MakeDetectSetup(const DetectArgs& a, const CLI::App& app) {
  DetectSetup s;
  detect::DetectOptions& opt = s.opt;
  fitness::BackendOptions& bopt = s.bopt;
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
  detect::VerifyOptions& v = opt.verify;
  if (app.count("--max-clutter")) v.max_clutter_fraction = a.max_clutter;
  if (app.count("--continuation-angle")) v.continuation_angle = a.continuation_angle;
  if (app.count("--continuation-tol")) v.continuation_tol_tau = a.continuation_tol;
  if (app.count("--veil-incidence")) v.veil_incidence = a.veil_incidence;
  if (app.count("--unobserved-incidence")) v.unobserved_incidence = a.unobserved_incidence;
  if (app.count("--voxel")) {
    if (!(a.voxel > 0) || !std::isfinite(a.voxel))
      Fail(ExitCode::kUsage, "--voxel " + Num(a.voxel) + " is invalid: expected metres > 0");
    opt.scene.voxel = a.voxel;
  }
  if (app.count("--max-range")) {
    if (!(a.max_range > 0) || !std::isfinite(a.max_range))
      Fail(ExitCode::kUsage,
           "--max-range " + Num(a.max_range) + " is invalid: expected metres > 0");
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
    Fail(ExitCode::kUsage, "--max-instances " + std::to_string(a.max_instances) +
                               " is invalid: expected >= 0 (0 = no limit)");
  opt.select.max_instances = a.max_instances;
  opt.time_budget_ms = a.time_budget_ms;
  opt.scene.remove_plane = a.remove_plane;
  opt.scene.sor = a.sor;
  opt.scene.flying_pixel_angle = a.depth_filter ? detect::SceneOptions::kFlyingPixelAngle : 0.0;
  opt.scene.depth_smoothing = a.depth_filter ? detect::SceneOptions::kDepthSmoothing : 0;
  opt.seed = a.seed;
  opt.threads = a.threads;
  if (!a.crop.empty()) {
    const auto v = ParseNumbers("--crop", a.crop, 6);
    Bounds b;
    b.min = {v[0], v[1], v[2]};
    b.max = {v[3], v[4], v[5]};
    if ((b.min.array() > b.max.array()).any())
      Fail(ExitCode::kUsage,
           "--crop '" + a.crop + "': expected xmin ymin zmin xmax ymax zmax with min <= max");
    opt.scene.crop = b;
  }
  if (!a.viewpoint.empty()) {
    const auto v = ParseNumbers("--viewpoint", a.viewpoint, 3);
    opt.scene.viewpoint = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  detect::ValidateOptions(opt);
  RequireSearchSize(opt.propose.search.population, opt.propose.search.generations,
                    opt.propose.swarms_per_seed, opt.time_budget_ms,
                    "--swarms (per model and seed position)");
  bopt.kind = ParseBackend(a.backend);
  bopt.strategy = ParseStrategy(a.strategy);
  bopt.field_voxel = float(a.field_voxel);
  bopt.threads = a.threads;
  s.method = both ? optim::MethodName(opt.propose.search.method) + "+" + opt.propose.generator_name
             : fpfh ? opt.propose.generator_name
                    : optim::MethodName(opt.propose.search.method);
  return s;
}

DetectRun RunDetect(const DetectArgs& a, const DetectSetup& setup, const io::ModelDatabase& db,
                    const Cloud& scene, const std::vector<std::string>& input_warnings,
                    std::chrono::steady_clock::time_point t_start, double load_ms) {
  const std::vector<std::string> geometry = CheckCloudGeometry(scene, "scene");
  const detect::DetectOptions& opt = setup.opt;
  std::string note;
  std::unique_ptr<fitness::Backend> backend = fitness::CreateBackend(setup.bopt, &note);
  if (!note.empty()) log::Info(note);

  const bool progress = log::ProgressEnabled();
  const detect::DetectResult r =
      detect::Detect(db, scene, opt, *backend, [&](int round, int g, double best) {
        if (progress)
          std::fprintf(stderr, "\rround %d generation %d  best %.3f", round + 1, g, best);
      });
  if (progress) std::fprintf(stderr, "\n");

  nlohmann::json out = ResultSkeleton("detect", r.status, a.seed);
  out["backend"] = {
      {"name", backend->name()}, {"device", backend->device()}, {"strategy", a.strategy}};
  out["models"] = ModelsField(a.models);
  out["method"] = setup.method;
  out["timing_ms"] = {{"load", load_ms},
                      {"prepare", r.timing.prepare},
                      {"search", r.timing.search},
                      {"refine", r.timing.refine},
                      {"total", MsSince(t_start)}};
  out["input"] = {
      {"points", scene.size()}, {"dropped_nan", r.dropped.nan}, {"dropped_inf", r.dropped.inf},
      {"dropped_flying", r.dropped_flying}};
  out["search"] = {{"particles", opt.propose.search.population},
                   {"generations", opt.propose.search.generations},
                   {"swarms", r.swarms},
                   {"rounds", r.rounds},
                   {"evaluations", r.evaluations},
                   {"tau", r.tau},
                   {"sensor_known", r.sensor_known},
                   {"scene_points", r.scene.size()}};
  for (const auto& d : r.detections) out["detections"].push_back(DetectionJson(d));
  for (const auto& d : r.candidates) out["candidates"].push_back(DetectionJson(d));
  for (const auto& w : db.warnings) out["warnings"].push_back(w);
  for (const auto& w : input_warnings) out["warnings"].push_back(w);
  for (const auto& w : geometry) out["warnings"].push_back(w);
  for (const auto& w : r.warnings) out["warnings"].push_back(w);
  const std::string name = backend->name();
  return {r, name, std::move(out)};
}

void AddDetectOptions(CLI::App* app, DetectArgs* args) {
  app->add_option("--models", args->models,
                  "Model database folder (default with --bop-dataset: DIR/models)");
  app->add_option("--scene", args->scene, "Scene cloud (PCD, PLY, XYZ; - for stdin)");
  AddBopInputOptions(app, &args->bop_input);
  app->add_option("--backend", args->backend, "auto | cuda | opencl | cpu")->capture_default_str();
  app->add_option("--strategy", args->strategy, "field | exact")->capture_default_str();
  app->add_option("--method", args->method,
                  "pso | pso-ring | de | fpfh (FPFH + geometric consistency, PCL) | both (PSO "
                  "swarms and FPFH hypotheses each round; the default where PCL is built)")
      ->capture_default_str();
  app->add_option("--max-instances", args->max_instances,
                  "At most this many detections (0 = no limit)");
  app->add_option("--min-score", args->min_score,
                  "Accept hypotheses scoring at least this, in [0, 1] (default 0.7)");
  AddVerifyOptions(app, args);
  app->add_option("--seed", args->seed, "Random seed (0 .. 2^64 - 1)")
      ->capture_default_str()
      ->check(SeedCheck());
  app->add_option("--json", args->json, "Write the result JSON here instead of stdout");
  app->add_option("--bop", args->bop, "Also write the detections as a BOP CSV");
  app->add_option("--bop-scene-id", args->scene_id, "scene_id of the BOP rows (with --scene)")
      ->capture_default_str();
  app->add_option("--bop-im-id", args->im_id, "im_id of the BOP rows (with --scene)")
      ->capture_default_str();
  app->add_option("--save-labels", args->save_labels,
                  "PLY: scene coloured by detection, posed models overlaid");
  app->add_flag("--remove-plane", args->remove_plane,
                "Remove the dominant (support) plane first (RANSAC)");
  app->add_option("--crop", args->crop, "Keep only \"xmin ymin zmin xmax ymax zmax\" (m)");
  app->add_option("--voxel", args->voxel, "Voxel-grid downsample the scene (m)");
  app->add_flag("--sor", args->sor, "Statistical outlier removal on the scene");
  app->add_flag("--depth-filter,!--no-depth-filter", args->depth_filter,
                "On an organized scan (a depth camera's PCD or BOP depth image): drop flying "
                "pixels at depth edges and smooth the depth along the rays, edges kept (on by "
                "default; an unorganized scan is never changed)")
      ->capture_default_str();
  app->add_option("--max-range", args->max_range,
                  "Drop scene points farther than this from the viewpoint (m)");
  app->add_option("--viewpoint", args->viewpoint,
                  "Sensor position \"x y z\" (default: the cloud's, else the origin)");
  app->add_option("--tau", args->tau,
                  "Robust truncation distance (m; default from the models' size)");
  app->add_option("--particles", args->particles, "Particles per swarm");
  app->add_option("--generations", args->generations, "Generations per swarm");
  app->add_option("--swarms", args->swarms, "Swarms per (model, seed position)");
  app->add_option("--rounds", args->rounds, "Explain-away rounds");
  app->add_option("--threads", args->threads,
                  "CPU threads (0 = all cores); a seeded run gives the same result with any count")
      ->capture_default_str();
  app->add_option("--field-voxel", args->field_voxel, "Distance-field voxel (m, 0 = default)");
  app->add_option("--time-budget-ms", args->time_budget_ms,
                  "Wall-clock budget (0 = none; best so far, status timeout)");
  app->add_flag("--fail-if-none", args->fail_if_none, "Exit 1 when nothing is detected");
  app->add_flag("--compete,!--no-compete", args->compete,
                "After the rounds, propose each detection's region again with every model and keep "
                "what explains it best")
      ->capture_default_str();
  app->add_flag("--device-loop", args->device_loop,
                "On a GPU backend, run the swarms on the device loop (opt-in: its kernels are "
                "checked on a GPU, the whole detector not yet)");
}

}  // namespace evorec::cli
