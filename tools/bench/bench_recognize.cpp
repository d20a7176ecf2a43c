// The recognition-latency table of evorec-bench: single-object recognition among the ten
// built-in models, the database loaded and its fields built once (a resident service), then
// one Recognize() per clean target under a random pose. Per configuration: the median and 95th
// percentile time of the call, correct-object and pose-success rates (RE < 5 deg and TE < 5 mm,
// or ADD-S < 0.1 d for symmetric models), against the host-loop configuration of the same run.
#include <algorithm>
#include <cstdio>
#include <sstream>

#include "bench.h"
#include "core/error.h"
#include "core/metrics.h"
#include "io/model_db.h"
#include "io/cloud_io.h"
#include "recognize/recognizer.h"
#include "scene/models.h"
#include "scene/target.h"

namespace evorec::bench {
namespace {

struct Config {
  std::string label;
  std::string backend;
  bool device_loop = false;
  int swarms = 4;
  int generations = 90;
  int refine_candidates = 3;
  double multistart_deg = -1;  // < 0: the recognizer's default
  bool refine = true;
};

struct Builtin {
  io::ModelDatabase db;
  std::vector<scene::SceneModel> scene;
  std::vector<std::vector<Point>> metric;  // <= 1000 model points for ADD / ADD-S
};

Builtin MakeBuiltin() {
  Builtin b;
  b.db.folder = "builtin";
  uint64_t seed = 1;
  for (scene::BuiltinModel& m : scene::BuiltinModels()) {
    io::Model model;
    model.name = m.name;
    model.file = "builtin:" + m.name;
    model.symmetric = m.symmetric;
    model.cloud = io::SampleMesh(m.mesh, 4000, seed++);
    model.centroid = Centroid(model.cloud.points);
    model.diameter = Diameter(model.cloud.points);
    b.metric.push_back(recognize::Subsample(model.cloud.points, 1000));
    b.db.models.push_back(std::move(model));
    b.scene.push_back({m.name, m.symmetric, std::move(m.mesh)});
  }
  return b;
}

Pose TruthPose(const nlohmann::ordered_json& truth) {
  const auto& o = truth.at("objects").at(0);
  Pose p;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.R(r, c) = o.at("R").at(size_t(3 * r + c)).get<double>();
    p.t[r] = o.at("t").at(size_t(r)).get<double>();
  }
  return p;
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}

int Run(int targets, const std::string& configs, bool quick) {
  const Builtin b = MakeBuiltin();
  std::vector<Config> list;
  std::stringstream ss(configs);
  for (std::string c; std::getline(ss, c, ',');) {
    Config k;
    k.label = c;
    // <backend>[-device][-n (no ICP)][-s<swarms>][-g<generations>][-r<refined>][-m<multistart step deg>]
    std::stringstream parts(c);
    std::string part;
    std::getline(parts, k.backend, '-');
    while (std::getline(parts, part, '-')) {
      if (part == "device") k.device_loop = true;
      else if (part == "n") k.refine = false;
      else if (part[0] == 's') k.swarms = std::stoi(part.substr(1));
      else if (part[0] == 'g') k.generations = std::stoi(part.substr(1));
      else if (part[0] == 'r') k.refine_candidates = std::stoi(part.substr(1));
      else if (part[0] == 'm') k.multistart_deg = std::stod(part.substr(1));
      else Fail(ExitCode::kUsage, "--configs: '" + part + "' in '" + c + "' is not device, n, s<N>, g<N>, r<N> or m<deg>");
    }
    list.push_back(k);
  }
  std::printf("## recognize: one target among %zu built-in models, clean, random pose; %d targets per row\n\n",
              b.db.models.size(), targets);
  std::printf("| config | backend (device) | device loop | swarms x particles x gens | median ms | p95 ms | "
              "prepare ms | search ms | refine ms | correct object | pose success | median vs first row |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  double first_median = 0;
  for (const Config& k : list) {
    fitness::BackendOptions bo;
    if (k.backend != "cpu" && k.backend != "opencl" && k.backend != "cuda")
      Fail(ExitCode::kUsage, "--configs: backend '" + k.backend + "' is not cpu, opencl or cuda");
    bo.kind = k.backend == "cpu"      ? fitness::BackendKind::kCpu
              : k.backend == "opencl" ? fitness::BackendKind::kOpenCL
                                      : fitness::BackendKind::kCuda;
    bo.strategy = fitness::Strategy::kField;
    std::unique_ptr<fitness::Backend> backend;
    try {
      backend = fitness::CreateBackend(bo);
    } catch (const Error& e) {
      std::printf("| %s | unavailable: %s |\n", k.label.c_str(), e.what());
      continue;
    }
    recognize::RecognizerOptions ro;
    ro.swarms = k.swarms;
    ro.search.generations = k.generations;
    ro.device_loop = k.device_loop;
    ro.refine_candidates = k.refine_candidates;
    ro.refine = k.refine;
    if (k.multistart_deg >= 0) ro.multistart_step_deg = k.multistart_deg;
    recognize::Recognizer rec(b.db, *backend, ro);
    std::vector<double> ms, prepare, search, refine;
    int correct = 0, success = 0;
    bool on_device = false;
    for (int i = -1; i < targets; ++i) {  // i = -1: warm-up (fields, uploads, graph capture)
      const size_t m = size_t(std::max(i, 0)) % b.db.models.size();
      scene::TargetOptions to;
      to.seed = 1000 + uint64_t(std::max(i, 0));
      to.points = quick ? 1000 : 4000;
      const scene::Scene target = scene::MakeTarget(b.scene[m], to);
      const double t0 = Now();
      const recognize::RecognizeResult r = rec.Recognize(target.cloud);
      if (i < 0) continue;
      ms.push_back((Now() - t0) * 1e3);
      prepare.push_back(r.timing.prepare);
      search.push_back(r.timing.search);
      refine.push_back(r.timing.refine);
      on_device = r.device_loop;
      const io::Model& model = b.db.models[m];
      const bool right = r.candidates.at(0).model == model.name;
      const Pose truth = TruthPose(target.truth), est = r.candidates.at(0).pose;
      const bool pose_ok = (RotationErrorDeg(est, truth) < 5.0 && TranslationError(est, truth, model.centroid) < 0.005) ||
                           (model.symmetric && AddS(est, truth, b.metric[m]) < 0.1 * model.diameter);
      correct += right;
      success += right && pose_ok;
    }
    const double med = Percentile(ms, 0.5);
    if (first_median == 0) first_median = med;
    std::printf("| %s | %s (%s) | %s | %d x %d x %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f %% | %.1f %% | %.2fx |\n",
                k.label.c_str(), backend->name().c_str(), backend->device().c_str(), on_device ? "yes" : "no",
                k.swarms, ro.search.population, k.generations, med, Percentile(ms, 0.95), Percentile(prepare, 0.5), Percentile(search, 0.5),
                Percentile(refine, 0.5), 100.0 * correct / targets, 100.0 * success / targets, first_median / med);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

Table MakeRecognizeTable() {
  return {"recognize", [](CLI::App& sub, bool& quick) -> TableRunner {
            auto targets = std::make_shared<int>(100);
            auto configs = std::make_shared<std::string>("cpu,cuda,cuda-device,cuda-device-n-s16-g45");
            sub.add_option("--targets", *targets, "clean targets per configuration (10 per model for 100)")
                ->capture_default_str();
            sub.add_option("--configs", *configs,
                           "comma-separated <backend>[-device][-n][-s<swarms>][-g<generations>][-r<refined>][-m<multistart deg>]")
                ->capture_default_str();
            return [targets, configs, &quick] { return Run(quick ? 4 : *targets, *configs, quick); };
          }};
}

}  // namespace evorec::bench
