// The CPU-path table of evorec-bench (issue 18 items 2, 3 and 5): `evorec recognize` on this
// machine's CPU, today's defaults against the fast path, in the same run. Workloads: the six
// Tombari scans (35-100k points) among the six Stanford models of ../shared/data, loaded as the
// CLI loads a model folder, and the README demo target (the mug, 3200 points) among the ten
// built-in models. Per row: cold (backend, fields and the first recognition, as one CLI run
// after loading) and warm (the database loaded, a second recognition) wall and CPU seconds
// (user + sys of the process), the stages' timers, and the answers' accuracy. Also the field
// builder against the per-sample kd-tree builder it replaced, and cpu against OpenCL (what
// `--backend auto` weighs).
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "bench.h"
#include "core/error.h"
#include "core/metrics.h"
#include "fitness/field_builder.h"
#include "geometry/neighbours.h"
#include "io/cloud_io.h"
#include "io/model_db.h"
#include "recognize/recognizer.h"
#include "scene/models.h"
#include "scene/target.h"

namespace evorec::bench {
namespace {

namespace fs = std::filesystem;

/// One way of running recognize: today's defaults or the fast path.
struct PathConfig {
  std::string label;
  int field_samples = 128;
  size_t search_points = 1000;
  size_t target_points = 4000;
  fitness::BackendKind backend = fitness::BackendKind::kCpu;
};

struct Job {
  std::string name;
  Cloud target;
  std::string truth_model;
  Pose truth;
  Eigen::Vector3d centroid;  ///< the true model's, for TranslationError
};

struct Workload {
  std::string name;
  io::ModelDatabase db;
  std::vector<Job> jobs;
};

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return in ? a + " " + b + " " + c : "unknown";
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

Pose ReadXf(const fs::path& path) {
  std::ifstream in(path);
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) in >> T(r, c);
  if (!in) Fail(ExitCode::kDataErr, "cannot read a 4x4 transform from " + path.string());
  return Pose::FromMatrix(T);
}

/// The six Stanford models as a model folder (links to the data, in a temporary folder) loaded
/// by io::LoadModelDatabase as `evorec recognize --models` does; Scene0-5 at sigma 0.3.
Workload Tombari(const fs::path& data, int scenes) {
  const fs::path root = data / "tombari-retrieval";
  const std::vector<std::string> names = {"bunny",     "dragon", "chinese_dragon",
                                          "armadillo", "buddha", "statuette"};
  const fs::path folder =
      fs::temp_directory_path() / ("evorec-bench-tombari-" + std::to_string(::getpid()));
  fs::create_directories(folder);
  for (const std::string& n : names)
    for (const auto& f : fs::directory_iterator(root / "models" / n))
      if (f.path().extension() == ".ply")
        fs::create_symlink(fs::absolute(f.path()), folder / (n + ".ply"));
  Workload w;
  w.name = "Tombari scan among 6 Stanford models";
  w.db = io::LoadModelDatabase(folder.string());
  fs::remove_all(folder);
  for (int s = 0; s < scenes; ++s) {
    Job j;
    j.name = "Scene" + std::to_string(s);
    j.target = io::ReadCloud((root / "scenes" / (j.name + "_0.3.ply")).string());
    j.truth_model = names[size_t(s)];  // ConfigScene<N>.ini: model N of the list above
    j.truth = ReadXf(root / "scenes" / (j.name + "-rs0.xf"));
    const io::Model* m = w.db.Find(j.truth_model);
    if (!m) Fail(ExitCode::kDataErr, "model " + j.truth_model + " missing from the database");
    j.centroid = m->centroid;
    w.jobs.push_back(std::move(j));
  }
  return w;
}

/// The ten built-in models and tools/run_demo.sh's target (mug, seed 1, 1 mm noise, 20 %
/// occluded: 3200 points).
Workload Demo() {
  Workload w;
  w.name = "README demo target among 10 built-in models";
  w.db.folder = "builtin";
  std::vector<scene::BuiltinModel> models = scene::BuiltinModels();
  uint64_t seed = 1;
  for (const scene::BuiltinModel& m : models) {
    io::Model model;
    model.name = m.name;
    model.file = "builtin:" + m.name;
    model.symmetric = m.symmetric;
    model.cloud = io::SampleMesh(m.mesh, 4000, seed++);
    model.centroid = Centroid(model.cloud.points);
    model.diameter = Diameter(model.cloud.points);
    w.db.models.push_back(std::move(model));
  }
  for (size_t i = 0; i < models.size(); ++i) {
    if (models[i].name != "mug") continue;
    scene::TargetOptions to;
    to.seed = 1;
    to.noise = 0.001;
    to.occlusion = 0.2;
    const scene::Scene s =
        scene::MakeTarget({models[i].name, models[i].symmetric, models[i].mesh}, to);
    Job j;
    j.name = "mug";
    j.target = s.cloud;
    j.truth_model = "mug";
    const auto& o = s.truth.at("objects").at(0);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) j.truth.R(r, c) = o.at("R").at(size_t(3 * r + c)).get<double>();
      j.truth.t[r] = o.at("t").at(size_t(r)).get<double>();
    }
    j.centroid = w.db.models[i].centroid;
    w.jobs.push_back(std::move(j));
  }
  return w;
}

struct Timed {
  double wall = 0, cpu = 0;
  recognize::RecognizeResult result;
};

template <class F>
Timed Time(F&& f) {
  Timed t;
  const double w0 = Now(), c0 = CpuSeconds();
  t.result = f();
  t.wall = Now() - w0;
  t.cpu = CpuSeconds() - c0;
  return t;
}

struct RowStats {
  std::vector<double> cold_wall, cold_cpu, warm_wall, warm_cpu, search, refine, re, te;
  int correct = 0, success = 0, n = 0;
};

RowStats RunPath(const Workload& w, const PathConfig& k) {
  RowStats s;
  for (const Job& j : w.jobs) {
    fitness::BackendOptions bo;
    bo.kind = k.backend;
    bo.strategy = fitness::Strategy::kField;
    bo.field_samples = k.field_samples;
    recognize::RecognizerOptions ro;  // evorec recognize's defaults (src/cli/cmd_recognize.cpp)
    ro.swarms = 4;
    ro.max_reference_points = 4000;
    ro.max_target_points = k.target_points;
    ro.search_target_points = std::min(k.search_points, k.target_points);
    std::unique_ptr<fitness::Backend> backend;
    std::unique_ptr<recognize::Recognizer> rec;
    const Timed cold = Time([&] {
      backend = fitness::CreateBackend(bo);
      rec = std::make_unique<recognize::Recognizer>(w.db, *backend, ro);
      return rec->Recognize(j.target);
    });
    const Timed warm = Time([&] { return rec->Recognize(j.target); });
    s.cold_wall.push_back(cold.wall);
    s.cold_cpu.push_back(cold.cpu);
    s.warm_wall.push_back(warm.wall);
    s.warm_cpu.push_back(warm.cpu);
    s.search.push_back(warm.result.timing.search);
    s.refine.push_back(warm.result.timing.refine);
    const recognize::Candidate& best = warm.result.candidates.at(0);
    const double re = RotationErrorDeg(best.pose, j.truth);
    const double te = TranslationError(best.pose, j.truth, j.centroid);
    const bool right = best.model == j.truth_model;
    s.re.push_back(re);
    s.te.push_back(te * 1e3);
    s.correct += right;
    s.success += right && re < 5.0 && te < 0.005;
    ++s.n;
  }
  return s;
}

void PrintRows(const Workload& w, const std::vector<PathConfig>& configs) {
  std::printf("\n### %s (%zu targets; one cold and one warm recognition each)\n\n", w.name.c_str(),
              w.jobs.size());
  std::printf(
      "| path | backend | field samples / search pts / target pts | cold wall s | cold CPU-s | "
      "warm wall s | warm CPU-s | warm search ms | warm refine ms | correct | pose success | "
      "median RE deg / TE mm | cold wall vs first | warm CPU vs first |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  double first_cold = 0, first_warm_cpu = 0;
  for (const PathConfig& k : configs) {
    RowStats s;
    try {
      s = RunPath(w, k);
    } catch (const Error& e) {
      std::printf("| %s | unavailable: %s |\n", k.label.c_str(), e.what());
      continue;
    }
    const double cw = Median(s.cold_wall), wc = Median(s.warm_cpu);
    if (first_cold == 0) first_cold = cw, first_warm_cpu = wc;
    std::printf(
        "| %s | %s | %d / %zu / %zu | %.3f | %.3f | %.3f | %.3f | %.0f | %.0f | %d/%d | %d/%d | "
        "%.2f / %.2f | %.2fx | %.2fx |\n",
        k.label.c_str(), device::KindName(k.backend), k.field_samples, k.search_points,
        k.target_points, cw, Median(s.cold_cpu), Median(s.warm_wall), wc, Median(s.search),
        Median(s.refine), s.correct, s.n, s.success, s.n, Median(s.re), Median(s.te),
        cw / first_cold, wc / first_warm_cpu);
    std::fflush(stdout);
  }
}

/// The builder before issue 18: one kd-tree query per sample, bounded by the previous sample's
/// neighbour (kept here as the baseline of the field row).
std::vector<float> PerSampleField(const std::vector<Point>& points,
                                  const fitness::FieldInfo& info) {
  const geometry::KdTree tree(points);
  std::vector<float> field(size_t(info.dims[0]) * info.dims[1] * info.dims[2]);
  size_t i = 0;
  for (int z = 0; z < info.dims[2]; ++z)
    for (int y = 0; y < info.dims[1]; ++y) {
      int seed = -1;
      for (int x = 0; x < info.dims[0]; ++x, ++i) {
        const Eigen::Vector3d q(info.origin[0] + x * info.voxel, info.origin[1] + y * info.voxel,
                                info.origin[2] + z * info.voxel);
        double bound =
            seed < 0
                ? geometry::NeighbourSearch::kUnbounded
                : std::sqrt(geometry::SquaredDistance(q, points[size_t(seed)].cast<double>())) *
                      (1.0 + 1e-9);
        double d2 = 0.0;
        seed = tree.Nearest(q, &d2, bound);
        if (seed < 0) seed = tree.Nearest(q, &d2);
        field[i] = float(d2);
      }
    }
  return field;
}

void FieldRows(const Workload& w) {
  std::printf("\n### distance fields of the %zu models of: %s (one thread)\n\n", w.db.models.size(),
              w.name.c_str());
  std::printf(
      "| samples along the longest side | samples | per-sample kd-tree s (CPU) | blocks s "
      "(CPU) | ratio | values identical |\n|---|---|---|---|---|---|\n");
  for (int samples : {128, 64}) {
    double old_cpu = 0, new_cpu = 0;
    size_t total = 0;
    bool same = true;
    for (const io::Model& m : w.db.models) {
      const Cloud c = Translated(m.cloud, m.centroid);
      const std::vector<Point> pts = recognize::Subsample(c.points, 4000);
      const fitness::FieldInfo info = fitness::PlanField(pts, 0.0f, samples);
      double c0 = CpuSeconds();
      const std::vector<float> a = PerSampleField(pts, info);
      old_cpu += CpuSeconds() - c0;
      c0 = CpuSeconds();
      const std::vector<float> b = fitness::BuildField(pts, info, 1);
      new_cpu += CpuSeconds() - c0;
      same = same && a == b;
      total += a.size();
    }
    std::printf("| %d | %zu | %.3f | %.3f | %.2fx | %s |\n", samples, total, old_cpu, new_cpu,
                new_cpu / old_cpu, same ? "yes" : "NO");
    std::fflush(stdout);
  }
}

int Run(const std::string& data, int scenes, bool opencl, bool fields_only, bool quick) {
  std::printf("## recognize on the CPU: today's defaults against the fast path (load average %s)\n",
              LoadAverage().c_str());
  const PathConfig today{"today's defaults", 128, 1000, 4000};
  const PathConfig fast{"fast path", 64, 500, 2000};
  std::vector<Workload> workloads;
  workloads.push_back(Demo());
  if (fs::exists(fs::path(data) / "tombari-retrieval"))
    workloads.push_back(Tombari(data, quick ? 1 : scenes));
  else
    std::printf("\n(no %s/tombari-retrieval: the Tombari rows are left out)\n", data.c_str());
  for (const Workload& w : workloads) {
    if (fields_only) break;
    std::vector<PathConfig> configs = {today, fast};
    if (opencl && &w == &workloads.front()) {
      PathConfig cl = today;
      cl.label = "today's defaults, OpenCL";
      cl.backend = fitness::BackendKind::kOpenCL;
      configs.push_back(cl);
    }
    PrintRows(w, configs);
  }
  if (!quick) FieldRows(workloads.back());
  std::printf("\n(load average at the end %s)\n", LoadAverage().c_str());
  return 0;
}

}  // namespace

Table MakeRecognizeCpuTable() {
  return {"recognize-cpu", [](CLI::App& sub, bool& quick) -> TableRunner {
            auto data = std::make_shared<std::string>("../shared/data");
            auto scenes = std::make_shared<int>(6);
            auto opencl = std::make_shared<bool>(false);
            auto fields_only = std::make_shared<bool>(false);
            sub.add_option("--data", *data, "the shared data folder (tombari-retrieval inside)")
                ->capture_default_str();
            sub.add_option("--scenes", *scenes, "Tombari scenes (Scene0 .. Scene<N-1>)")
                ->check(CLI::Range(1, 6))
                ->capture_default_str();
            sub.add_flag("--opencl", *opencl,
                         "also the demo on the OpenCL backend (PoCL here: what --backend auto "
                         "passes over)");
            sub.add_flag("--fields-only", *fields_only, "only the distance-field rows");
            return [=, &quick] { return Run(*data, *scenes, *opencl, *fields_only, quick); };
          }};
}

}  // namespace evorec::bench
