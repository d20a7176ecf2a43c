// `evorec-scene`: the built-in model set, simulated single-object scans (the paper's protocol
// plus a virtual range sensor) and cluttered multi-object scans, each with ground-truth JSON.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/error.h"
#include "core/log.h"
#include "core/seed.h"
#include "core/version.h"
#include "io/atomic_file.h"
#include "io/cloud_io.h"
#include "io/model_db.h"
#include "io/organized_pcd.h"
#include "io/output_plan.h"
#include "scene/load.h"
#include "scene/models.h"
#include "scene/target.h"
#include "from_bop_cmd.h"
#ifdef EVOREC_HAVE_BULLET
#include "pile_cmd.h"
#endif

namespace fs = std::filesystem;
using namespace evorec;

namespace {

std::vector<double> ParseNumbers(const std::string& text, size_t count, const std::string& option) {
  std::istringstream in(text);
  std::vector<double> v;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double x = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0' || !std::isfinite(x))
      Fail(ExitCode::kUsage, option + " \"" + text + "\": '" + token + "' is not a finite number");
    v.push_back(x);
  }
  if (v.size() != count)
    Fail(ExitCode::kUsage, option + " \"" + text + "\": expected " + std::to_string(count) +
                               " numbers, found " + std::to_string(v.size()));
  return v;
}

Pose ParsePose(const std::string& text) {
  const std::vector<double> v = ParseNumbers(text, 16, "--pose");
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i) T(i / 4, i % 4) = v[size_t(i)];
  const Pose p = Pose::FromMatrix(T);
  if ((p.R.transpose() * p.R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || p.R.determinant() < 0 ||
      T.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    Fail(ExitCode::kUsage, "--pose: expected a rigid 4x4 transform, row-major (rotation orthonormal, "
                           "det +1, last row 0 0 0 1)");
  return p;
}

// Where the truth should point to find the models: the folder relative to the truth's folder.
std::string ModelsRef(const std::string& models, const std::string& truth) {
  std::error_code ec;
  const fs::path m = fs::weakly_canonical(fs::absolute(models), ec);
  const fs::path t = fs::weakly_canonical(fs::absolute(truth), ec).parent_path();
  const fs::path rel = m.lexically_relative(t);
  return rel.empty() ? m.string() : rel.generic_string();
}

// Both outputs checked before the models are loaded: distinct, not a file of the database the
// scene is made from, a cloud extension, a writable folder; then --force.
void CheckOutputs(const std::string& cloud, const std::string& truth, bool force,
                  const std::string& models_dir) {
  io::CheckOutputPlan({{"--out", cloud, io::OutputKind::kCloud}, {"--truth", truth}},
                      io::ModelDatabaseFiles(models_dir));
  std::error_code ec;
  for (const std::string& f : {cloud, truth})
    if (!force && fs::exists(f, ec))
      Fail(ExitCode::kCantCreate, f + ": already exists; pass --force to overwrite");
}

void WriteScene(const scene::Scene& s, const std::string& cloud, const std::string& truth) {
  // Only PCD keeps an organized image; other formats get its finite points.
  std::string ext = fs::path(cloud).extension().string();
  for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  if (s.width > 0 && ext == ".pcd") {
    io::WriteOrganizedPcd(cloud, s.cloud, s.width, s.height, true);
  } else if (s.width > 0) {
    Cloud finite = s.cloud;
    DropNonFinite(finite);
    io::WriteCloud(cloud, finite, io::Format::kAuto, true);
  } else {
    io::WriteCloud(cloud, s.cloud, io::Format::kAuto, true);
  }
  io::WriteFileAtomic(truth, s.truth.dump(2) + "\n", true);
  log::Info("wrote " + cloud + " (" + std::to_string(s.cloud.size()) + " points) and " + truth);
}

scene::NoiseKind ParseNoiseKind(const std::string& s) {
  return s == "gaussian" ? scene::NoiseKind::kGaussian : scene::NoiseKind::kUniform;
}

constexpr double kMaxClutterSamples = 5e7;  // as --points for one object
constexpr double kMaxSensorBins = 1e7;  // 4000 x 2500; the default is 640 x 480

struct SensorArgs {
  std::string origin, fov = "60 45", resolution = "640 480";
  void Add(CLI::App* app) {
    app->add_option("--sensor-origin", origin, "Sensor position \"x y z\" (metres, scene frame)");
    app->add_option("--fov", fov, "Field of view \"horizontal vertical\" in degrees")->capture_default_str();
    app->add_option("--resolution", resolution, "Angular bins \"columns rows\"")->capture_default_str();
  }
  void Apply(scene::RangeSensor& s, std::optional<Eigen::Vector3d>& o) const {
    const auto f = ParseNumbers(fov, 2, "--fov"), r = ParseNumbers(resolution, 2, "--resolution");
    s.fov_h_deg = f[0];
    s.fov_v_deg = f[1];
    if (r[0] != std::floor(r[0]) || r[1] != std::floor(r[1]) || r[0] < 1 || r[1] < 1 || r[0] > 20000 ||
        r[1] > 20000)
      Fail(ExitCode::kUsage, "--resolution \"" + resolution + "\": expected two whole numbers in 1 .. 20000");
    // A range image holds one bin per column x row: 20000 x 20000 would be gigabytes (case 34).
    if (r[0] * r[1] > kMaxSensorBins)
      Fail(ExitCode::kUsage, "--resolution \"" + resolution + "\": " + std::to_string(int64_t(r[0] * r[1])) +
                                 " bins (about " + std::to_string(int64_t(r[0] * r[1] * 24 / 1e6)) +
                                 " MB of range image): at most " + std::to_string(int64_t(kMaxSensorBins)));
    s.width = int(r[0]);
    s.height = int(r[1]);
    if (!origin.empty()) {
      const auto v = ParseNumbers(origin, 3, "--sensor-origin");
      o = Eigen::Vector3d(v[0], v[1], v[2]);
    }
  }
};

const scene::SceneModel& FindModel(const std::vector<scene::SceneModel>& models, const std::string& name,
                                   const std::string& dir) {
  std::string names;
  for (const auto& m : models) {
    if (m.name == name) return m;
    names += (names.empty() ? "" : ", ") + m.name;
  }
  Fail(ExitCode::kUsage, "--model " + name + ": not in " + dir + " (it has: " + names + ")");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"evorec-scene: built-in models and simulated scans with ground truth.", "evorec-scene"};
  app.require_subcommand(1);
  app.set_version_flag("--version", kVersion);
  bool quiet = false, force = false;
  int verbose = 0;
  app.add_flag("-q,--quiet", quiet, "Only errors on stderr");
  app.add_flag("-v,--verbose", verbose, "More detail on stderr");
  app.footer(
      "Examples:\n"
      "  evorec-scene models --out scenes/models\n"
      "  evorec-scene target --models scenes/models --model mug --out t.pcd --truth t.json \\\n"
      "      --seed 1 --noise 0.002 --occlusion 0.4\n"
      "  evorec-scene clutter --models scenes/models --objects 6 --plane --distractors 2 \\\n"
      "      --out c.pcd --truth c.json --seed 3\n"
      "  evorec-scene from-bop --dataset tyol --scene-id 2 --im-id 0 --out s.pcd --truth s.json");

  std::string out_dir;
  CLI::App* models_cmd = app.add_subcommand("models", "Write the built-in model set (meshes + models.json)");
  models_cmd->add_option("--out", out_dir, "Folder to write")->required();
  models_cmd->add_flag("--force", force, "Overwrite existing files");
  models_cmd->footer("Example:\n  evorec-scene models --out scenes/models");

  scene::TargetOptions t;
  std::string models_dir, model_name, cloud_out, truth_out, noise_kind = "uniform", axis = "z", occlusion_model = "slab", pose;
  SensorArgs target_sensor;
  CLI::App* target_cmd = app.add_subcommand("target", "One model under a random pose, degraded");
  target_cmd->add_option("--models", models_dir, "Model database folder")->required();
  target_cmd->add_option("--model", model_name, "Model name")->required();
  target_cmd->add_option("--out", cloud_out, "Output cloud (.pcd/.ply/.xyz)")->required();
  target_cmd->add_option("--truth", truth_out, "Output ground-truth JSON")->required();
  target_cmd->add_option("--seed", t.seed, "Random seed (0 .. 2^64 - 1)")
      ->capture_default_str()
      ->check(CLI::Validator([](std::string& v) { return SeedProblem(v); }, "SEED"));
  target_cmd->add_option("--points", t.points, "Surface samples before any removal")->capture_default_str();
  target_cmd->add_option("--noise", t.noise, "Noise in metres (uniform: half-range per coordinate; "
                                             "gaussian: sigma along the sensor ray)")->capture_default_str();
  target_cmd->add_option("--noise-kind", noise_kind, "uniform|gaussian")
      ->capture_default_str()
      ->check(CLI::IsMember({"uniform", "gaussian"}));
  target_cmd->add_option("--occlusion", t.occlusion, "Fraction of points removed from the top along the axis")->capture_default_str();
  target_cmd->add_option("--occlusion-axis", axis, "x|y|z (scene frame)")
      ->capture_default_str()
      ->check(CLI::IsMember({"x", "y", "z"}));
  target_cmd->add_option("--occlusion-model", occlusion_model,
                         "slab: the top fraction along the axis; ray: a board between the sensor "
                         "and the model hides that fraction along the sensor's rays (seeded edge)")
      ->capture_default_str()
      ->check(CLI::IsMember({"slab", "ray"}));
  target_cmd->add_option("--translation", t.translation, "Random translation up to +-M per axis")->capture_default_str();
  target_cmd->add_option("--pose", pose, "Fixed pose: 16 numbers, row-major 4x4 model->scene");
  target_cmd->add_flag("--sensor", t.sensor, "Keep only what a virtual range sensor sees");
  target_cmd->add_flag("--range-image", t.range_image,
                       "With --sensor: keep only the nearest point per angular bin (resolution)");
  target_cmd->add_option("--sensor-distance", t.sensor_distance, "Default sensor: this far above the centroid")->capture_default_str();
  target_cmd->add_option("--dropout", t.dropout, "Probability of dropping each point")->capture_default_str();
  target_cmd->add_option("--voxel", t.voxel, "Voxel downsampling edge in metres (0 = off)")->capture_default_str();
  target_cmd->add_flag("--force", force, "Overwrite existing files");
  target_sensor.Add(target_cmd);
  target_cmd->footer(
      "Degradations, in this order: sensor visibility (exact ray cast per sample; with --range-image\n"
      "only the nearest sample per angular bin), occlusion (remove the top F of the points along the axis, or with\n"
      "--occlusion-model ray the F of them behind a board seen from the sensor), dropout, noise, voxel.\n"
      "Example:\n  evorec-scene target --models scenes/models --model mug --out t.pcd --truth t.json "
      "--seed 1 --noise 0.005 --occlusion 0.4");

  scene::ClutterOptions c;
  std::string clutter_noise_kind = "gaussian";
  SensorArgs clutter_sensor;
  CLI::App* clutter_cmd = app.add_subcommand("clutter", "Several models on a plane, with mutual occlusion");
  clutter_cmd->add_option("--models", models_dir, "Model database folder")->required();
  clutter_cmd->add_option("--objects", c.objects, "Number of object instances (repeats allowed)")->capture_default_str();
  clutter_cmd->add_option("--out", cloud_out, "Output cloud")->required();
  clutter_cmd->add_option("--truth", truth_out, "Output ground-truth JSON")->required();
  clutter_cmd->add_option("--seed", c.seed, "Random seed (0 .. 2^64 - 1)")
      ->capture_default_str()
      ->check(CLI::Validator([](std::string& v) { return SeedProblem(v); }, "SEED"));
  clutter_cmd->add_option("--points", c.points, "Surface samples per instance")->capture_default_str();
  clutter_cmd->add_flag("--plane", c.plane, "Include the support plane's points");
  clutter_cmd->add_flag("--range-image", c.range_image,
                        "Keep only the nearest point per angular bin (resolution)");
  clutter_cmd->add_option("--distractors", c.distractors, "Spheres/cylinders not in the database")->capture_default_str();
  clutter_cmd->add_option("--noise", c.noise, "Noise in metres")->capture_default_str();
  clutter_cmd->add_option("--noise-kind", clutter_noise_kind, "uniform|gaussian")
      ->capture_default_str()
      ->check(CLI::IsMember({"uniform", "gaussian"}));
  clutter_cmd->add_option("--dropout", c.dropout, "Probability of dropping each point")->capture_default_str();
  clutter_cmd->add_option("--voxel", c.voxel, "Voxel downsampling edge in metres (0 = off)")->capture_default_str();
  clutter_cmd->add_option("--elevation", c.elevation_deg, "Sensor elevation above the plane (degrees)")->capture_default_str();
  clutter_cmd->add_flag("--force", force, "Overwrite existing files");
  clutter_sensor.Add(clutter_cmd);
  clutter_cmd->footer("Example:\n  evorec-scene clutter --models scenes/models --objects 6 --plane "
                      "--out c.pcd --truth c.json --seed 3");

  scene_tool::FromBopArgs from_bop;
  CLI::App* from_bop_cmd = scene_tool::AddFromBopCommand(app, from_bop);
#ifdef EVOREC_HAVE_BULLET
  scene_tool::PileArgs pile;
  CLI::App* pile_cmd = scene_tool::AddPileCommand(app, pile, models_dir, cloud_out, truth_out, force);
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s (see evorec-scene --help)\n", e.what());
    return int(ExitCode::kUsage);
  }
  log::SetLevel(quiet ? log::Level::kQuiet : verbose ? log::Level::kDebug : log::Level::kInfo);
  try {
    if (models_cmd->parsed()) {
      scene::WriteBuiltinModels(out_dir, force);
      log::Info("wrote 10 models and models.json to " + out_dir);
      return 0;
    }
    if (target_cmd->parsed()) {
      t.noise_kind = ParseNoiseKind(noise_kind);
      t.occlusion_axis = axis == "x" ? 0 : axis == "y" ? 1 : 2;
      t.occlusion_model = occlusion_model == "ray" ? scene::OcclusionModel::kRay : scene::OcclusionModel::kSlab;
      if (!pose.empty()) t.pose = ParsePose(pose);
      target_sensor.Apply(t.sensor_params, t.sensor_origin);
      CheckOutputs(cloud_out, truth_out, force, models_dir);
      const auto models = scene::LoadSceneModels(models_dir);
      t.cloud_name = fs::path(cloud_out).filename().string();
      t.models_ref = ModelsRef(models_dir, truth_out);
      WriteScene(scene::MakeTarget(FindModel(models, model_name, models_dir), t), cloud_out, truth_out);
      return 0;
    }
    if (clutter_cmd->parsed()) {
      // --points is per instance: 200 objects x 5e7 would be 1e10 samples (case 34).
      const double samples = double(c.objects) * double(c.points);
      if (samples > kMaxClutterSamples)
        Fail(ExitCode::kUsage, "--objects " + std::to_string(c.objects) + " x --points " +
                                   std::to_string(c.points) + " = " + std::to_string(int64_t(samples)) +
                                   " surface samples (about " + std::to_string(int64_t(samples * 24 / 1e6)) +
                                   " MB): at most " + std::to_string(int64_t(kMaxClutterSamples)));
      c.noise_kind = ParseNoiseKind(clutter_noise_kind);
      clutter_sensor.Apply(c.sensor_params, c.sensor_origin);
      CheckOutputs(cloud_out, truth_out, force, models_dir);
      const auto models = scene::LoadSceneModels(models_dir);
      c.cloud_name = fs::path(cloud_out).filename().string();
      c.models_ref = ModelsRef(models_dir, truth_out);
      WriteScene(scene::MakeClutter(models, c), cloud_out, truth_out);
      return 0;
    }
    if (from_bop_cmd->parsed()) {
      scene_tool::RunFromBop(from_bop);
      return 0;
    }
#ifdef EVOREC_HAVE_BULLET
    if (pile_cmd->parsed()) {
      scene::PileOptions p = scene_tool::PileOptionsOf(pile);
      CheckOutputs(cloud_out, truth_out, force, models_dir);
      const auto models = scene::LoadSceneModels(models_dir);
      p.cloud_name = fs::path(cloud_out).filename().string();
      p.models_ref = ModelsRef(models_dir, truth_out);
      WriteScene(scene::MakePile(models, p), cloud_out, truth_out);
      return 0;
    }
#endif
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return int(e.code());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of host memory; try fewer --points\n");
    return int(ExitCode::kTempFail);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: internal: %s\n", e.what());
    return int(ExitCode::kSoftware);
  }
  return int(ExitCode::kUsage);
}
