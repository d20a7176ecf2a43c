// The detection table of evorec-bench (issue #8): how the time and peak memory of
// `evorec detect` grow with the number of models in the database, the scene's points and the
// instances in it. Scenes are seeded clutter (scene::MakeClutter, the built-in models, a support
// plane removed by RANSAC, 1 mm noise), scored like tests/detect/detect_experiment.
//
// Every row runs in a fresh child process (this binary re-executed with the hidden --row
// option), so its peak memory is that child's VmHWM, with nothing left over from earlier rows;
// the mark is reset (/proc/self/clear_refs) once the models are loaded and the scene made, so
// it is the peak during the detect calls: the backend, its fields and the detector. Times are the median of --reps calls
// of Detect() (a fresh backend each, as the CLI does), in the child.
#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include "bench.h"
#include "clutter_fixture.h"  // tests/detect: the built-in database, truth matching
#include "core/error.h"
#include "detect/detector.h"

namespace evorec::bench {
namespace {

struct Row {
  std::string backend = "cpu";
  int models = 5, instances = 5;
  size_t points = 50000;  ///< target scene size (the scene is rescaled once to get near it)
  int reps = 3, threads = 0, generations = -1;  ///< generations < 0: the detector's default
};

std::string Spec(const Row& r) {
  std::ostringstream s;
  s << r.backend << ':' << r.models << ':' << r.instances << ':' << r.points << ':' << r.reps << ':' << r.threads
    << ':' << r.generations;
  return s.str();
}

Row ParseSpec(const std::string& spec) {
  Row r;
  std::stringstream in(spec);
  std::string f;
  std::vector<std::string> v;
  while (std::getline(in, f, ':')) v.push_back(f);
  if (v.size() != 7) Fail(ExitCode::kUsage, "--row: expected backend:models:instances:points:reps:threads:gens, got '" + spec + "'");
  r.backend = v[0];
  r.models = std::stoi(v[1]), r.instances = std::stoi(v[2]);
  r.points = size_t(std::stoul(v[3]));
  r.reps = std::stoi(v[4]), r.threads = std::stoi(v[5]), r.generations = std::stoi(v[6]);
  return r;
}

/// A kB field of /proc/self/status (VmHWM, VmRSS); 0 when unreadable.
long StatusKb(const char* field) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind(field, 0) == 0) return std::atol(line.c_str() + std::strlen(field) + 1);
  return 0;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// The child: one row, one result line on stdout.
int RunRow(const std::string& spec) {
  const Row row = ParseSpec(spec);
  fitness::BackendOptions bo;
  if (row.backend == "cpu") bo.kind = fitness::BackendKind::kCpu;
  else if (row.backend == "opencl") bo.kind = fitness::BackendKind::kOpenCL;
  else if (row.backend == "cuda") bo.kind = fitness::BackendKind::kCuda;
  else Fail(ExitCode::kUsage, "backend '" + row.backend + "' is not cpu, opencl or cuda");
  bo.threads = row.threads;
  try {
    fitness::CreateBackend(bo);
  } catch (const Error& e) {
    std::printf("ROW unavailable %s\n", e.what());
    return 0;
  }
  // The first `models` built-in models; the scene's instances are drawn from them.
  const io::ModelDatabase& all = detect::testing::BuiltinDatabase();
  io::ModelDatabase db;
  db.folder = all.folder;
  std::vector<std::string> names;
  for (int m = 0; m < row.models && m < int(all.models.size()); ++m) {
    db.models.push_back(all.models[size_t(m)]);
    names.push_back(all.models[size_t(m)].name);
  }
  const auto scene_models = detect::testing::SceneModels(names);
  scene::ClutterOptions co;
  co.seed = 2000;
  co.objects = size_t(row.instances);
  co.plane = true;
  co.noise = 0.001;
  co.points = std::max<size_t>(300, row.points / size_t(2 * row.instances));
  scene::Scene sc = scene::MakeClutter(scene_models, co);
  // One rescale of the samples per instance towards the target size (the plane and the
  // occlusion make the cloud's size a smooth but unknown function of it).
  if (!sc.cloud.empty()) {
    co.points = std::max<size_t>(300, size_t(double(co.points) * double(row.points) / double(sc.cloud.size())));
    sc = scene::MakeClutter(scene_models, co);
  }
  const auto truth = detect::testing::TruthObjects(sc.truth);
  detect::DetectOptions o;
  o.scene.remove_plane = true;
  o.seed = 1;
  o.threads = row.threads;
  if (row.generations >= 0) o.propose.search.generations = row.generations;
  // The detector's own peak: the setup (the built-in database is written and loaded whole)
  // peaks higher than a small detect, so the high-water mark is reset here (Linux >= 4.0)
  // after handing freed heap back; the row then reports the peak during the detect calls.
  malloc_trim(0);
  bool reset = false;
  if (FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
    reset = std::fputs("5", f) >= 0;
    reset = (std::fclose(f) == 0) && reset;
  }
  const long rss_before = StatusKb("VmRSS:");
  std::vector<double> total, search, refine, refine_cpu;
  detect::testing::Tally tally;
  for (int rep = 0; rep < std::max(1, row.reps); ++rep) {
    auto backend = fitness::CreateBackend(bo);
    const double t0 = Now();
    const detect::DetectResult r = detect::Detect(db, sc.cloud, o, *backend);
    total.push_back(Now() - t0);
    search.push_back(r.timing.search / 1e3);
    refine.push_back(r.timing.refine / 1e3);
    refine_cpu.push_back(r.timing.refine_cpu / 1e3);
    tally = detect::testing::Evaluate(db, truth, r.detections);
  }
  std::printf("ROW ok %d %zu %.4f %.4f %.4f %.4f %.4f %.4f %d %d %d %d %ld %ld\n", reset ? 1 : 0, sc.cloud.size(), Median(total),
              *std::min_element(total.begin(), total.end()), *std::max_element(total.begin(), total.end()),
              Median(search), Median(refine), Median(refine_cpu), tally.found, tally.relevant,
              tally.detections, tally.false_positives, StatusKb("VmHWM:"), rss_before);
  return 0;
}

struct Result {
  bool ok = false;
  std::string why;
  size_t points = 0;
  double median = 0, min = 0, max = 0, search = 0, refine = 0, refine_cpu = 0;
  int found = 0, relevant = 0, detections = 0, fps = 0;
  long hwm_kb = 0, before_kb = 0;
  bool reset = false;  ///< hwm_kb is the peak during the detect calls only
};

// The parent: re-executes this binary for one row and parses its line.
Result Spawn(const Row& row) {
  Result res;
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  if (n <= 0) {
    res.why = "cannot find /proc/self/exe";
    return res;
  }
  exe[n] = 0;
  const std::string cmd = "'" + std::string(exe) + "' detect --row " + Spec(row);
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) {
    res.why = "cannot start a child";
    return res;
  }
  std::string out;
  char buf[4096];
  while (fgets(buf, sizeof(buf), p)) out += buf;
  const int status = pclose(p);
  const size_t at = out.rfind("ROW ");
  if (at == std::string::npos || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    res.why = "child failed (status " + std::to_string(status) + ")";
    return res;
  }
  std::istringstream in(out.substr(at + 4));
  std::string kind;
  in >> kind;
  if (kind != "ok") {
    std::getline(in, res.why);
    res.why = "unavailable:" + res.why;
    return res;
  }
  int reset = 0;
  in >> reset >> res.points >> res.median >> res.min >> res.max >> res.search >> res.refine >> res.refine_cpu >> res.found >>
      res.relevant >> res.detections >> res.fps >> res.hwm_kb >> res.before_kb;
  res.ok = bool(in);
  res.reset = reset != 0;
  if (!res.ok) res.why = "unreadable child output";
  return res;
}

int Run(bool quick, const std::vector<std::string>& backends, const std::string& rows_spec, int reps, int threads) {
  // models:instances:points rows; default: a sweep of each axis around 5 models, 5 instances, 50k points.
  std::string spec = rows_spec;
  if (spec.empty())
    spec = quick ? "1:1:3000,2:3:6000"
                 : "5:5:50000,1:5:50000,3:5:50000,10:5:50000,5:5:12000,5:5:25000,5:5:100000,5:1:50000,5:3:50000,5:8:50000";
  std::vector<Row> rows;
  std::stringstream ss(spec);
  for (std::string r; std::getline(ss, r, ',');) {
    Row row;
    int m = 0, i = 0;
    long p = 0;
    if (std::sscanf(r.c_str(), "%d:%d:%ld", &m, &i, &p) != 3 || m < 1 || i < 1 || p < 100)
      Fail(ExitCode::kUsage, "--rows: '" + r + "' is not models:instances:points (>= 1, >= 1, >= 100)");
    row.models = m, row.instances = i, row.points = size_t(p);
    row.reps = quick ? 1 : reps;
    row.threads = threads;
    row.generations = quick ? 10 : -1;
    rows.push_back(row);
  }
  std::printf("## detect: time and peak memory vs models, scene points and instances\n\n"
              "Seeded clutter (seed 2000) of the database's models, the first m built-in ones (mallet, ewer, "
              "burner, horse, mug, box_book, box_bar, box_cereal, box_small, box_cube), support plane removed; %s; median of %d runs per row, each row in a fresh process. Peak = that process's "
              "VmHWM during the detect calls (reset after loading the models and making the scene), before = its "
              "RSS then, detect's own = peak - before.\n\n",
              threads > 0 ? ("detector and CPU backend on " + std::to_string(threads) + " threads").c_str()
                          : "detector and CPU backend on all cores",
              quick ? 1 : reps);
  std::printf("| backend | models | instances | scene points | time s (min-max) | search s | refine s | refine CPU s | "
              "peak MB (before) | detect's own MB | found / relevant | detections (FP) | time vs first row | "
              "own memory vs first row |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  double first_time = 0, first_peak = 0;
  int rc = 0;
  for (const std::string& b : backends) {
    for (Row row : rows) {
      row.backend = b;
      const Result r = Spawn(row);
      if (!r.ok) {
        std::printf("| %s | %d | %d | ~%zu | %s |  |  |  |  |  |  |  |  |  |\n", b.c_str(), row.models, row.instances,
                    row.points, r.why.c_str());
        std::fflush(stdout);
        if (r.why.rfind("unavailable", 0) == 0) break;  // the backend's other rows would say the same
        rc = 1;
        continue;
      }
      const double peak = double(r.hwm_kb) / 1024.0, before = double(r.before_kb) / 1024.0;
      const double own = std::max(0.0, peak - before);
      if (first_time == 0) first_time = r.median, first_peak = std::max(own, 1e-3);
      std::printf("| %s | %d | %d | %zu | %.2f (%.2f-%.2f) | %.2f | %.2f | %.2f | %.0f (%.0f)%s | %.0f | %d / %d | %d (%d) | %.2fx | %.2fx |\n",
                  b.c_str(), row.models, row.instances, r.points, r.median, r.min, r.max, r.search, r.refine,
                  r.refine_cpu, peak, before, r.reset ? "" : " whole process", own, r.found, r.relevant,
                  r.detections, r.fps, r.median / first_time, own / first_peak);
      std::fflush(stdout);
    }
  }
  return rc;
}

}  // namespace

Table MakeDetectTable() {
  return {"detect", [](CLI::App& sub, bool& quick) -> TableRunner {
            auto backends = std::make_shared<std::vector<std::string>>(std::vector<std::string>{"cpu", "cuda"});
            auto rows = std::make_shared<std::string>();
            auto reps = std::make_shared<int>(3);
            auto threads = std::make_shared<int>(0);
            auto row = std::make_shared<std::string>();
            sub.add_option("--backends", *backends, "fitness backends (cpu, opencl, cuda); unavailable ones print one row")
                ->delimiter(',')
                ->capture_default_str();
            sub.add_option("--rows", *rows,
                           "comma-separated models:instances:points (default: 5:5:50000 and sweeps of each axis)");
            sub.add_option("--reps", *reps, "runs per row (median)")->capture_default_str();
            sub.add_option("--threads", *threads, "detector and CPU backend threads (0 = all cores)")
                ->capture_default_str();
            sub.add_option("--row", *row, "internal: run one row in this process")->group("");
            return [&quick, backends, rows, reps, threads, row] {
              if (!row->empty()) return RunRow(*row);
              return Run(quick, *backends, *rows, std::max(1, *reps), std::max(0, *threads));
            };
          }};
}

}  // namespace evorec::bench
