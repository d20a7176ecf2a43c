// The §5.2 timing table: the same recognition on one CPU thread, all cores, OpenCL and CUDA.
#include "timing.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "core/deadline.h"
#include "core/error.h"
#include "core/log.h"
#include "fitness/backend.h"
#include "recognize/recognizer.h"

namespace evorec::experiments {
namespace {

struct Config {
  fitness::BackendKind kind;
  fitness::Strategy strategy;
  int threads;
  int generations;
  int repeats;
};

}  // namespace

std::vector<TimingRow> RunTiming(const ModelSet& models, bool quick) {
  scene::TargetOptions to;
  to.seed = 7;
  to.points = quick ? 1000 : 4000;  // quick: a smoke run, brute force on 4k points takes seconds
  const Cloud target = scene::MakeTarget(models.scene.at(0), to).cloud;
  io::ModelDatabase db = models.db;
  if (quick) db.models.resize(2);
  const int all = int(std::max(1u, std::thread::hardware_concurrency()));
  const int field_gens = quick ? 5 : 90, field_reps = quick ? 1 : 3;
  // Brute force costs ~N_T * N_R per particle: a few generations give the per-generation rate.
  const int exact_gens = quick ? 0 : 2;
  std::vector<Config> configs;
  for (fitness::Strategy s : {fitness::Strategy::kField, fitness::Strategy::kExact}) {
    const bool field = s == fitness::Strategy::kField;
    const int g = field ? field_gens : exact_gens, reps = field ? field_reps : 1;
    configs.push_back({fitness::BackendKind::kCpu, s, 1, g, reps});
    if (all > 1) configs.push_back({fitness::BackendKind::kCpu, s, all, g, reps});
    configs.push_back({fitness::BackendKind::kOpenCL, s, 0, g, reps});
    configs.push_back({fitness::BackendKind::kCuda, s, 0, g, reps});
  }
  std::vector<TimingRow> rows;
  for (const Config& c : configs) {
    fitness::BackendOptions bo;
    bo.kind = c.kind;
    bo.strategy = c.strategy;
    bo.threads = c.threads;
    std::unique_ptr<fitness::Backend> backend;
    try {
      backend = fitness::CreateBackend(bo);
    } catch (const Error& e) {
      if (e.code() != ExitCode::kUnavailable) throw;
      log::Info(std::string("timing: skipped (") + e.what() + ")");
      continue;
    }
    recognize::RecognizerOptions ro;
    ro.search.generations = c.generations;
    ro.refine = false;
    const auto t0 = std::chrono::steady_clock::now();
    recognize::Recognizer rec(db, *backend, ro);
    WarmUp(*backend, int(db.models.size()));
    TimingRow row;
    row.setup_ms = MsSince(t0);
    row.backend = backend->name();
    row.device = backend->device();
    row.strategy = c.strategy == fitness::Strategy::kField ? "field" : "exact";
    row.threads = c.kind == fitness::BackendKind::kCpu ? c.threads : 0;
    row.references = int(db.models.size());
    row.particles = ro.search.population;
    row.target_points = target.size();
    row.generations = c.generations;
    row.repeats = c.repeats;
    std::vector<double> times;
    for (int r = 0; r < c.repeats; ++r) times.push_back(rec.Recognize(target).timing.search);
    std::sort(times.begin(), times.end());
    row.search_ms = times[times.size() / 2];
    // Generation 0 evaluates the initial population too: g generations are g + 1 evaluations.
    row.projected_90_ms = row.search_ms * 91.0 / double(c.generations + 1);
    log::Info("timing: " + row.backend + " " + row.strategy + " threads " + std::to_string(row.threads) +
              ": " + std::to_string(row.search_ms) + " ms for " + std::to_string(c.generations) +
              " generations");
    rows.push_back(row);
  }
  return rows;
}

std::string TimingCsvHeader() {
  return "backend,device,strategy,threads,references,particles,target_points,generations,repeats,"
         "setup_ms,search_ms,projected_90_ms";
}

std::string TimingCsvLine(const TimingRow& r) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.6g,%.6g,%.6g", r.setup_ms, r.search_ms, r.projected_90_ms);
  std::string device = r.device;
  std::replace(device.begin(), device.end(), ',', ';');
  return r.backend + "," + device + "," + r.strategy + "," + std::to_string(r.threads) + "," +
         std::to_string(r.references) + "," + std::to_string(r.particles) + "," +
         std::to_string(r.target_points) + "," + std::to_string(r.generations) + "," +
         std::to_string(r.repeats) + "," + buf;
}

}  // namespace evorec::experiments
