// evorec-soak: many recognitions in one process (load the database, read a target file,
// recognize, write the result JSON atomically) on the CPU and OpenCL backends, watching
// VmRSS/VmHWM and the open file descriptors for growth. Exit 1 on growth beyond the tolerance.
//   evorec-soak [--iterations 1000] [--backend cpu,opencl] [--rebuild-every 250] [--quick]
#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/cloud_io.h"
#include "io/model_db.h"
#include "recognize/recognizer.h"
#include "scene/load.h"
#include "scene/models.h"
#include "scene/target.h"

namespace fs = std::filesystem;
using namespace evorec;

namespace {

struct Sample {
  size_t iteration = 0;
  long rss_kb = 0, hwm_kb = 0;
  size_t fds = 0;
};

long StatusKb(const std::string& key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind(key + ":", 0) == 0) return std::stol(line.substr(key.size() + 1));
  return -1;
}

size_t OpenFds() {
  size_t n = 0;
  for (auto it = fs::directory_iterator("/proc/self/fd"); it != fs::directory_iterator(); ++it) ++n;
  return n;
}

// fitness::Layout appends each new target and compacts once the garbage exceeds half the
// buffer, so the device buffer may legitimately reach 2x its live size: the bound judged here.
size_t DeviceLimit(size_t after_rebuild) { return 2 * after_rebuild + (1u << 20); }

Sample Measure(size_t i) { return {i, StatusKb("VmRSS"), StatusKb("VmHWM"), OpenFds()}; }

// Inputs: three built-in models at 300 points and eight small targets (400 samples each).
void MakeInputs(const std::string& dir) {
  const std::string full = dir + "/full", db = dir + "/db";
  scene::WriteBuiltinModels(full, true);
  fs::create_directories(db);
  nlohmann::json models = {{"models", nlohmann::json::array()}};
  for (const char* m : {"mug", "horse", "box_cube"}) {
    fs::copy_file(full + "/" + m + ".ply", db + "/" + m + ".ply", fs::copy_options::overwrite_existing);
    models["models"].push_back({{"name", m}, {"file", std::string(m) + ".ply"}, {"points", 300}});
  }
  io::WriteFileAtomic(db + "/models.json", models.dump(1));
  const auto scene_models = scene::LoadSceneModels(db);
  for (int k = 0; k < 8; ++k) {
    scene::TargetOptions t;
    t.seed = uint64_t(k + 1);
    t.points = 400;
    t.noise = 0.001;
    io::WriteCloud(dir + "/target" + std::to_string(k) + ".pcd",
                   scene::MakeTarget(scene_models[size_t(k) % scene_models.size()], t).cloud);
  }
}

struct Outcome {
  std::vector<Sample> samples;
  std::vector<size_t> device_bytes;  ///< Backend::DeviceBytes() at each checkpoint
  double seconds = 0;
  size_t correct = 0;
};

// The library's intended use: a backend and a Recognizer per model database, many Recognize
// calls; both are torn down and rebuilt every `rebuild_every` recognitions, so their teardown
// (host and device memory, OpenCL objects) is soaked too.
// With `reuse_backend`, one backend serves every rebuilt database: its references are released
// (Backend::ClearReferences) before the next recognizer uploads its own, so device memory stays flat.
Outcome Soak(const std::string& dir, fitness::BackendKind kind, size_t iterations,
             const std::vector<size_t>& checkpoints, size_t rebuild_every, bool reuse_backend) {
  recognize::RecognizerOptions opt;
  opt.search.population = 12;
  opt.search.generations = 8;
  opt.max_target_points = opt.max_reference_points = 300;
  opt.search_target_points = 150;
  fitness::BackendOptions bopt;
  bopt.kind = kind;
  std::unique_ptr<io::ModelDatabase> db;
  std::unique_ptr<fitness::Backend> backend;
  std::unique_ptr<recognize::Recognizer> recognizer;
  Outcome o;
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t i = 1; i <= iterations; ++i) {
    if (!recognizer || i % rebuild_every == 1) {
      recognizer.reset();  // the old ones go first: their memory must come back
      if (reuse_backend && backend) backend->ClearReferences();
      else backend.reset();
      db = std::make_unique<io::ModelDatabase>(io::LoadModelDatabase(dir + "/db"));
      if (!backend) backend = fitness::CreateBackend(bopt);
      recognizer = std::make_unique<recognize::Recognizer>(*db, *backend, opt);
    }
    const size_t k = i % 8;
    const Cloud target = io::ReadCloud(dir + "/target" + std::to_string(k) + ".pcd");
    const recognize::RecognizeResult res = recognizer->Recognize(target);
    const std::string expected = std::vector<std::string>{"mug", "horse", "box_cube"}[k % 3];
    if (res.candidates.front().model == expected) ++o.correct;
    nlohmann::json out = {{"iteration", i}, {"model", res.candidates.front().model},
                          {"fitness", res.candidates.front().fitness}};
    io::WriteFileAtomic(dir + "/result.json", out.dump());
    for (size_t c : checkpoints)
      if (c == i) {
        o.samples.push_back(Measure(i));
        o.device_bytes.push_back(backend->DeviceBytes());
      }
  }
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"evorec-soak: repeated recognitions in one process, watching memory and file descriptors"};
  size_t iterations = 1000, backend_every = 250;
  std::string backends = "cpu,opencl";
  bool quick = false, reuse_backend = false;
  double rss_tolerance_mb = 2, hwm_tolerance_mb = 2;
  app.add_option("--iterations", iterations, "Recognitions per backend")->capture_default_str();
  app.add_option("--backend", backends, "Comma-separated: cpu, opencl")->capture_default_str();
  app.add_option("--rebuild-every", backend_every,
                 "Rebuild the database, backend and recognizer every N recognitions")
      ->capture_default_str();
  app.add_option("--rss-tolerance-mb", rss_tolerance_mb, "Allowed VmRSS growth after the warm-up")
      ->capture_default_str();
  app.add_option("--hwm-tolerance-mb", hwm_tolerance_mb, "Allowed VmHWM growth after the warm-up")
      ->capture_default_str();
  size_t report_every = 0;
  app.add_option("--report-every", report_every, "Also sample every N recognitions (0 = only 10, 10%, end)");
  app.add_flag("--quick", quick, "80 recognitions per backend, rebuilt every 20 (the ctest variant)");
  app.add_flag("--reuse-backend", reuse_backend,
               "Keep one backend for every rebuild, releasing its references (ClearReferences)");
  CLI11_PARSE(app, argc, argv);
  // glibc raises its mmap threshold each time a large mmapped block is freed, so a rebuilt backend's
  // buffers (PoCL's are host memory) then come from the heap and stay mapped after they are freed:
  // VmRSS stepped by ~16 MB at random rebuilds without any leak. A fixed threshold returns freed
  // large blocks to the system, so VmRSS tracks live memory and growth means a leak.
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  if (quick) iterations = 80, backend_every = 20;
  if (iterations < 20) iterations = 20;
  if (backend_every < 1) backend_every = 1;
  // Checkpoints: 10, 10% and the end, as reported; growth is judged from 10 recognitions after
  // the first rebuild (the allocator settles there: a one-time step of ~30 MB on the CPU
  // backend, flat afterwards) to the end.
  const size_t tenth = std::max<size_t>(20, iterations / 10);
  const size_t mid = backend_every + 10 < iterations ? backend_every + 10 : tenth;
  std::vector<size_t> checkpoints = {10, tenth, iterations};
  if (mid != tenth) checkpoints.push_back(mid);
  for (size_t i = report_every; report_every > 0 && i < iterations; i += report_every)
    checkpoints.push_back(i);
  std::sort(checkpoints.begin(), checkpoints.end());
  checkpoints.erase(std::unique(checkpoints.begin(), checkpoints.end()), checkpoints.end());

  const std::string dir = (fs::temp_directory_path() / ("evorec_soak_" + std::to_string(getpid()))).string();
  int rc = 0;
  try {
    MakeInputs(dir);
    std::map<std::string, fitness::BackendKind> kinds = {{"cpu", fitness::BackendKind::kCpu},
                                                         {"opencl", fitness::BackendKind::kOpenCL}};
    std::stringstream list(backends);
    std::string name;
    while (std::getline(list, name, ',')) {
      if (!kinds.count(name)) throw Error(ExitCode::kUsage, "--backend " + name + ": expected cpu or opencl");
      Outcome o;
      try {
        o = Soak(dir, kinds[name], iterations, checkpoints, backend_every, reuse_backend);
      } catch (const Error& e) {
        if (e.code() != ExitCode::kUnavailable) throw;
        std::printf("%-7s skipped: %s\n", name.c_str(), e.what());
        continue;
      }
      std::printf("%-7s %zu recognitions in %.1f s (%.1f ms each), %zu/%zu correct\n", name.c_str(),
                  iterations, o.seconds, 1000 * o.seconds / double(iterations), o.correct, iterations);
      for (size_t j = 0; j < o.samples.size(); ++j) {
        const Sample& s = o.samples[j];
        std::printf("  after %5zu: VmRSS %7.1f MB  VmHWM %7.1f MB  open fds %zu  device %.1f MB\n",
                    s.iteration, s.rss_kb / 1024.0, s.hwm_kb / 1024.0, s.fds, o.device_bytes[j] / 1048576.0);
      }
      const Sample& a = *std::find_if(o.samples.begin(), o.samples.end(),
                                      [&](const Sample& x) { return x.iteration == mid; });
      const size_t a_index = size_t(&a - o.samples.data());
      const Sample& b = o.samples.back();
      const double drss = (b.rss_kb - a.rss_kb) / 1024.0, dhwm = (b.hwm_kb - a.hwm_kb) / 1024.0;
      const bool ok = drss <= rss_tolerance_mb && dhwm <= hwm_tolerance_mb && b.fds <= a.fds &&
                      o.device_bytes.back() <= (reuse_backend ? o.device_bytes[a_index] + (1u << 20)
                                                              : DeviceLimit(o.device_bytes[a_index]));
      std::printf("  growth %zu -> %zu: VmRSS %+.1f MB (tolerance %.0f), VmHWM %+.1f MB (tolerance %.0f), "
                  "fds %+ld, device %+.2f MB (limit %s): %s\n", a.iteration,
                  b.iteration, drss, rss_tolerance_mb, dhwm, hwm_tolerance_mb, long(b.fds) - long(a.fds),
                  (double(o.device_bytes.back()) - double(o.device_bytes[a_index])) / 1048576.0,
                  reuse_backend ? "+1 MB: references released at every rebuild"
                                : "2x + 1 MB: compaction at half garbage",
                  ok ? "ok" : "GROWTH");
      if (!ok) rc = 1;
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    rc = int(e.code());
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  return rc;
}
