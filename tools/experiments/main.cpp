// evorec-experiments: reproduces the paper's experiments (Figs. 3, 4, 5, 7 and the §5.2 timing)
// on the built-in models and writes one CSV per experiment plus meta.json for report.py.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "io/atomic_file.h"
#include "runner.h"
#include "timing.h"

namespace evorec::experiments {
namespace {

struct Sizes {
  int runs = 100;  ///< fig3/fig4/fig5 runs per cell
  int reps = 50;   ///< recognition repetitions per object
};

struct Plan {
  Sizes sizes;
  std::vector<std::string> methods;  ///< pso-global, pso-ring, de, fpfh, fpfh-prerejective
  bool quick = false;
  int generations = 90;     ///< the paper's budget (quick: fewer)
  int fpfh_hypotheses = 0;  ///< 0 = the baseline's default (quick: fewer)
  int models = 10;          ///< recognition targets: the first `models` built-in objects
  int swarms = 4;           ///< evorec configuration: swarms per reference
  int fpfh_reps = 0;        ///< recognition repetitions for FPFH (0 = reps); it costs ~10x more
  size_t recognition_points = 1000;  ///< recognition: target subsampled to this for the search
  // recognition, evorec config (evorec recognize's defaults): --target-points, --search-points,
  // --field-samples
  size_t evorec_points = 2000, evorec_search_points = 500;
  int evorec_field_samples = 64;
  double field_voxel = 0;  ///< 0 = default; quick: coarse fields build in a fraction of the time
  int first_rep = 0;       ///< recognition: first repetition (to extend an earlier run's seeds)
  double minutes = 0;      ///< time box of the whole run (0 = none), shared by the experiments
  std::set<std::string> configs = {"paper", "evorec"};  ///< recognition: configurations to run
  std::set<std::string> conditions;  ///< recognition: condition labels to run (empty = all)
  fitness::BackendKind backend = fitness::BackendKind::kCpu;  ///< of the evolutionary methods
  bool device_loop = false;                                   ///< with cuda: the search on the card
  scene::OcclusionModel occlusion_model =
      scene::OcclusionModel::kSlab;  ///< of every occluded target
};

/// Share of the time box per experiment: recognition among ten references costs the most.
double Share(const std::string& experiment) {
  if (experiment == "fig3") return 0.08;
  if (experiment == "fig4") return 0.08;
  if (experiment == "fig5") return 0.16;
  if (experiment == "recognition") return 0.64;
  return 0.04;
}

const std::vector<double> kNoise = {0.001, 0.002, 0.005, 0.01};
const std::vector<double> kOcclusion = {0.2, 0.4, 0.6, 0.8};

bool IsFpfh(const std::string& m) { return m == "fpfh" || m == "fpfh-prerejective"; }

std::string Label(const char* prefix, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%s%g", prefix, v);
  return buf;
}

Job Base(const Plan& p, const std::string& experiment, const std::string& method, int run) {
  Job j;
  j.generations = p.generations;
  j.field_voxel = p.field_voxel;
  j.fpfh_iterations = p.fpfh_hypotheses;
  j.experiment = experiment;
  j.method = method;
  j.model = 0;  // the mallet, target and reference (the paper's §5.1-5.3)
  j.target_seed = 1000 + uint64_t(run);
  j.search_seed = 1 + uint64_t(run);
  j.backend = p.backend;
  j.device_loop = p.device_loop;
  j.occlusion_model = p.occlusion_model;
  return j;
}

std::vector<Job> Fig3(const Plan& p) {
  std::vector<Job> jobs;
  for (int r = 0; r < p.sizes.runs; ++r)
    for (const auto& m : p.methods) jobs.push_back(Base(p, "fig3", m, r));
  return jobs;
}

std::vector<Job> Fig4(const Plan& p) {
  // The paper's 0.7, 1.3, 2.3, 3.2 s on its GPU are ~20, 37, 65, 90 of its 35 ms generations;
  // 1, 3 and 10 generations are the budgets below them.
  const std::vector<int> gens =
      p.quick ? std::vector<int>{1, 5} : std::vector<int>{1, 3, 10, 20, 37, 65, 90};
  const std::vector<std::pair<int, int>> fpfh =  // (hypotheses, ICP iterations)
      p.quick
          ? std::vector<std::pair<int, int>>{{10, 0}, {50, 10}}
          : std::vector<std::pair<int, int>>{{10, 0}, {30, 5}, {100, 10}, {300, 20}, {1000, 50}};
  std::vector<Job> jobs;
  for (int r = 0; r < p.sizes.runs; ++r) {
    for (const auto& m : p.methods) {
      if (IsFpfh(m)) {
        for (auto [h, icp] : fpfh) {
          Job j = Base(p, "fig4", m, r);
          j.fpfh_iterations = h;
          j.fpfh_icp = icp;
          j.budget = h;
          j.condition = Label("h", h);
          jobs.push_back(j);
        }
      } else {
        for (int g : gens) {
          Job j = Base(p, "fig4", m, r);
          j.generations = g;
          j.budget = g;
          j.condition = Label("g", g);
          jobs.push_back(j);
        }
      }
    }
  }
  return jobs;
}

void Degrade(Job& j, double noise, double occlusion) {
  j.noise = noise;
  j.occlusion = occlusion;
  const bool ray = j.occlusion_model == scene::OcclusionModel::kRay;
  j.condition = noise > 0       ? Label("noise", noise)
                : occlusion > 0 ? Label(ray ? "raycut" : "occlusion", occlusion)
                                : "clean";
}

std::vector<Job> Fig5(const Plan& p) {
  std::vector<Job> jobs;
  for (int r = 0; r < p.sizes.runs; ++r) {
    for (const auto& m : p.methods) {
      for (double n : kNoise) {
        Job j = Base(p, "fig5", m, r);
        Degrade(j, n, 0);
        jobs.push_back(j);
      }
      for (double o : kOcclusion) {
        Job j = Base(p, "fig5", m, r);
        Degrade(j, 0, o);
        jobs.push_back(j);
      }
    }
  }
  return jobs;
}

/// Fig. 7 and issue 6: recognition among all ten models. Every method runs the paper's
/// clean / noisy / occluded trio; pso-global also runs every level in the paper's
/// configuration (1 swarm, no ICP) and in evorec's (4 swarms + ICP) for the before/after.
std::vector<Job> Recognition(const Plan& p, int n_models) {
  std::vector<std::pair<double, double>> trio = {{0, 0}, {0.005, 0}, {0, 0.4}};
  std::vector<std::pair<double, double>> every = {{0, 0}};
  for (double n : kNoise) every.push_back({n, 0});
  for (double o : kOcclusion) every.push_back({0, o});
  if (p.quick) every = trio;
  std::vector<Job> jobs;
  const int fpfh_reps = p.fpfh_reps > 0 ? std::min(p.fpfh_reps, p.sizes.reps) : p.sizes.reps;
  const int n = std::min(n_models, p.models);
  auto add = [&](int r, int model, const std::string& method, const std::string& config,
                 double noise, double occlusion) {
    Job j = Base(p, "recognition", method, r);
    j.model = model;
    j.all_references = true;
    j.config = config;
    j.max_target_points = p.recognition_points;
    j.target_seed = 100000 + uint64_t(r) * 100 + uint64_t(model);
    if (config == "evorec") {
      // evorec recognize's defaults: the search sees a subsample, ranking and ICP a larger one.
      j.swarms = p.swarms;
      j.refine = true;
      j.max_target_points = p.evorec_points;
      j.search_target_points = p.evorec_search_points;
      j.field_samples = p.evorec_field_samples;
    }
    Degrade(j, noise, occlusion);
    if (!p.configs.count(config) || (!p.conditions.empty() && !p.conditions.count(j.condition)))
      return;
    jobs.push_back(j);
  };
  // Per repetition: the evolutionary runs of every object first, then the (10x dearer) FPFH
  // runs, so a time box cuts FPFH repetitions before it cuts objects.
  for (int r = p.first_rep; r < p.sizes.reps; ++r) {
    for (int model = 0; model < n; ++model) {
      for (const auto& m : p.methods) {
        if (IsFpfh(m)) continue;
        const bool full = m == "pso-global";
        for (auto [no, oc] : full ? every : trio) add(r, model, m, "paper", no, oc);
        if (full)
          for (auto [no, oc] : every) add(r, model, m, "evorec", no, oc);
      }
    }
    if (r >= fpfh_reps) continue;
    for (int model = 0; model < n; ++model)
      for (const auto& m : p.methods)
        if (IsFpfh(m))
          for (auto [no, oc] : p.quick ? std::vector<std::pair<double, double>>{{0, 0}} : trio)
            add(r, model, m, "paper", no, oc);
  }
  return jobs;
}

void WriteCsv(const std::string& path, const std::vector<Row>& rows) {
  std::string text = CsvHeader() + "\n";
  for (const Row& r : rows) text += CsvLine(r) + "\n";
  io::WriteFileAtomic(path, text);
}

int Main(int argc, char** argv) {
  CLI::App app{
      "evorec-experiments: the paper's experiments on the built-in models (CSV + meta.json)"};
  std::string out = "experiments-out";
  bool quick = false;
  Plan plan;
  std::string only = "fig3,fig4,fig5,recognition,timing";
  std::string methods = "pso-global,pso-ring,de,fpfh";
  int workers = 0;
  app.add_option("--out", out, "output folder (created)")->capture_default_str();
  app.add_flag("--quick", quick, "every experiment at a tiny size (the test-suite run)");
  app.add_option("--runs", plan.sizes.runs, "runs per cell of fig3/fig4/fig5")
      ->capture_default_str();
  app.add_option("--reps", plan.sizes.reps, "recognition repetitions per object")
      ->capture_default_str();
  app.add_option("--fpfh-reps", plan.fpfh_reps, "recognition repetitions for FPFH (0 = --reps)")
      ->capture_default_str();
  app.add_option("--recognition-points", plan.recognition_points,
                 "recognition: target points the search uses (subsampled)")
      ->capture_default_str();
  app.add_option("--evorec-points", plan.evorec_points,
                 "recognition, evorec config: target points the ranking and ICP use "
                 "(recognize --target-points)")
      ->capture_default_str();
  app.add_option("--evorec-search-points", plan.evorec_search_points,
                 "recognition, evorec config: target points the search uses (--search-points)")
      ->capture_default_str();
  app.add_option("--evorec-field-samples", plan.evorec_field_samples,
                 "recognition, evorec config: field samples along each model's longest side "
                 "(--field-samples)")
      ->capture_default_str();
  app.add_option("--minutes", plan.minutes,
                 "time box (0 = none): each experiment stops starting runs once the run passes its "
                 "cumulative "
                 "share (fig3 8 %, fig4 8 %, fig5 16 %, recognition 64 %, timing 4 %; timing "
                 "itself is not boxed); runs not started are "
                 "left out")
      ->capture_default_str();
  app.add_option("--first-rep", plan.first_rep,
                 "recognition: first repetition index (extends an earlier run with new seeds)")
      ->capture_default_str();
  std::string configs = "paper,evorec", conditions, occlusion_model = "slab";
  app.add_option(
         "--occlusion-model", occlusion_model,
         "occlusion of the targets: slab (the top fraction along z, the paper's; conditions "
         "occlusionF) or ray (a board seen from the generator's sensor; conditions raycutF)")
      ->check(CLI::IsMember({"slab", "ray"}))
      ->capture_default_str();
  app.add_option("--configs", configs,
                 "recognition: configurations to run (paper = 1 swarm, no ICP; evorec = the "
                 "recognize defaults)")
      ->capture_default_str();
  app.add_option("--conditions", conditions,
                 "recognition: comma-separated condition labels to run, e.g. "
                 "clean,noise0.01,occlusion0.6 (empty = all)");
  app.add_option("--only", only, "comma-separated experiments to run")->capture_default_str();
  app.add_option("--methods", methods, "comma-separated methods (fpfh-prerejective is extra)")
      ->capture_default_str();
  app.add_option("--workers", workers, "parallel runs (0 = all cores)")->capture_default_str();
  std::string backend = "cpu";
  app.add_option(
         "--backend", backend,
         "fitness backend of the evolutionary methods: cpu or cuda (times are then the GPU's, not "
         "comparable with the paper's CPU rows)")
      ->check(CLI::IsMember({"cpu", "cuda"}))
      ->capture_default_str();
  app.add_flag("--device-loop", plan.device_loop,
               "with --backend cuda: the whole search of the evolutionary methods on the card (the "
               "resident loop), as evorec recognize --device-loop");
  CLI11_PARSE(app, argc, argv);
  plan.backend = backend == "cuda" ? fitness::BackendKind::kCuda : fitness::BackendKind::kCpu;
  if (plan.device_loop && plan.backend != fitness::BackendKind::kCuda)
    Fail(ExitCode::kUsage, "--device-loop needs --backend cuda");

  std::ostringstream command;
  for (int i = 0; i < argc; ++i) command << (i ? " " : "") << argv[i];
  plan.quick = quick;
  if (quick) {
    plan.sizes = {2, 1};
    plan.generations = 10;
    plan.fpfh_hypotheses = 50;
    plan.models = 2;
    plan.swarms = 2;
    plan.field_voxel = 0.008;
  }
  if (plan.sizes.runs < 1 || plan.sizes.reps < 1)
    Fail(ExitCode::kUsage, "--runs and --reps must be >= 1 (got " +
                               std::to_string(plan.sizes.runs) + ", " +
                               std::to_string(plan.sizes.reps) + ")");
  const std::set<std::string> known_methods = {"pso-global", "pso-ring", "de", "fpfh",
                                               "fpfh-prerejective"};
  std::stringstream ms(methods);
  for (std::string m; std::getline(ms, m, ',');) {
    if (!known_methods.count(m))
      Fail(ExitCode::kUsage,
           "--methods: '" + m +
               "' is unknown; expected pso-global, pso-ring, de, fpfh or fpfh-prerejective");
#ifndef EVOREC_HAVE_PCL
    if (IsFpfh(m)) {
      std::cerr << "note: " << m << " skipped: this build has no PCL baseline\n";
      continue;
    }
#endif
    plan.methods.push_back(m);
  }
  auto split = [](const std::string& text) {
    std::set<std::string> out;
    std::stringstream ss(text);
    for (std::string e; std::getline(ss, e, ',');)
      if (!e.empty()) out.insert(e);
    return out;
  };
  plan.occlusion_model =
      occlusion_model == "ray" ? scene::OcclusionModel::kRay : scene::OcclusionModel::kSlab;
  plan.configs = split(configs);
  for (const auto& c : plan.configs)
    if (c != "paper" && c != "evorec")
      Fail(ExitCode::kUsage, "--configs: '" + c + "' is unknown; expected paper or evorec");
  plan.conditions = split(conditions);
  std::set<std::string> selected;
  std::stringstream os(only);
  for (std::string e; std::getline(os, e, ',');) {
    if (e != "fig3" && e != "fig4" && e != "fig5" && e != "recognition" && e != "timing")
      Fail(ExitCode::kUsage,
           "--only: '" + e + "' is unknown; expected fig3, fig4, fig5, recognition or timing");
    selected.insert(e);
  }
  if (workers <= 0) workers = int(std::max(1u, std::thread::hardware_concurrency()));
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec)
    Fail(ExitCode::kCantCreate,
         "--out " + out + ": cannot create the folder (" + ec.message() + ")");

  const ModelSet models = MakeModelSet(4000);
  nlohmann::ordered_json meta;
  meta["command"] = command.str();
  meta["quick"] = quick;
  meta["runs"] = plan.sizes.runs;
  meta["reps"] = plan.sizes.reps;
  meta["workers"] = workers;
  meta["fpfh_reps"] =
      plan.fpfh_reps > 0 ? std::min(plan.fpfh_reps, plan.sizes.reps) : plan.sizes.reps;
  meta["generations"] = plan.generations;
  meta["fpfh_hypotheses"] = plan.fpfh_hypotheses;
  meta["recognition_models"] = plan.models;
  meta["evorec_swarms"] = plan.swarms;
  meta["methods"] = plan.methods;
  meta["started_utc"] = std::time(nullptr);
  meta["wall_s"] = nlohmann::ordered_json::object();
  meta["counts"] = nlohmann::ordered_json::object();
  meta["planned"] = nlohmann::ordered_json::object();
  meta["minutes"] = plan.minutes;
  meta["first_rep"] = plan.first_rep;
  meta["recognition_points"] = plan.recognition_points;
  meta["evorec_points"] = plan.evorec_points;
  meta["evorec_search_points"] = plan.evorec_search_points;
  meta["evorec_field_samples"] = plan.evorec_field_samples;
  meta["configs"] = plan.configs;
  meta["occlusion_model"] = occlusion_model;
  meta["conditions"] = plan.conditions;
  meta["backend"] = backend;
  meta["device_loop"] = plan.device_loop;
  const auto run_start = std::chrono::steady_clock::now();
  double total_share = 0, cumulative_share = 0;
  for (const auto& e : selected) total_share += Share(e);
  auto run = [&](const std::string& name, const std::vector<Job>& jobs) {
    if (!selected.count(name)) return;
    const auto t0 = std::chrono::steady_clock::now();
    // Deadlines are cumulative shares from the start, so time an experiment leaves unused
    // passes to the next one.
    cumulative_share += Share(name) / total_share;
    auto deadline = std::chrono::steady_clock::time_point::max();
    if (plan.minutes > 0)
      deadline =
          run_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double>(plan.minutes * 60.0 * cumulative_share));
    size_t last_pct = 0;
    const std::vector<Row> rows = RunJobs(
        models, jobs, workers,
        [&](size_t done, size_t total) {
          const size_t pct = done * 100 / total;
          if (pct >= last_pct + 10 || done == total) {
            last_pct = pct;
            std::cerr << name << ": " << done << "/" << total << " runs\n";
          }
        },
        deadline);
    WriteCsv(out + "/" + name + ".csv", rows);
    meta["wall_s"][name] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    meta["counts"][name] = rows.size();
    meta["planned"][name] = jobs.size();
  };
  run("fig3", Fig3(plan));
  run("fig4", Fig4(plan));
  run("fig5", Fig5(plan));
  run("recognition", Recognition(plan, int(models.db.models.size())));
  if (selected.count("timing")) {
    const auto t0 = std::chrono::steady_clock::now();
    std::string text = TimingCsvHeader() + "\n";
    for (const TimingRow& r : RunTiming(models, quick)) text += TimingCsvLine(r) + "\n";
    io::WriteFileAtomic(out + "/timing.csv", text);
    meta["wall_s"]["timing"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  io::WriteFileAtomic(out + "/meta.json", meta.dump(2) + "\n");
  std::cerr << "wrote " << out << "/\n";
  return 0;
}

}  // namespace
}  // namespace evorec::experiments

int main(int argc, char** argv) {
  try {
    return evorec::experiments::Main(argc, argv);
  } catch (const evorec::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return static_cast<int>(e.code());
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return static_cast<int>(evorec::ExitCode::kSoftware);
  }
}
