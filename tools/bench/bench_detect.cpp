// The detection table of evorec-bench (issues #8, #16): how the time and peak memory of
// `evorec detect` grow with the number of models in the database, the scene's points and the
// instances in it. Scenes are seeded piles (scene::MakePile: the first five built-in models
// dropped by Bullet and scanned by the depth camera or the laser; the database is the first m
// built-in models; fewer points by a seeded random subset) or, with --scene clutter, seeded
// clutter (scene::MakeClutter, 1 mm noise); support plane removed by RANSAC, scored like
// tests/detect/detect_experiment (piles: instances >= 15 % visible; clutter: >= 40 %).
// --baseline EXE runs every row also with another evorec-bench (e.g. one built from main) right
// after this one's, under the same load, and prints the ratios and whether the detections are
// identical (a hash of every detection's model, pose, score and explained points, to the bit).
//
// Every row runs in a fresh child process (this binary re-executed with the hidden --row
// option), so its peak memory is that child's VmHWM, with nothing left over from earlier rows;
// the mark is reset (/proc/self/clear_refs) once the models are loaded and the scene made, so
// it is the peak during the detect calls: the backend, its fields and the detector. Times are the
// median of --reps calls of Detect() (a fresh backend each, as the CLI does), in the child.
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
#include "bench_detect_scene.h"
#include "clutter_fixture.h"  // tests/detect: the built-in database, truth matching
#include "core/error.h"
#include "detect/detector.h"

namespace evorec::bench {
namespace {

struct Row {
  std::string backend = "cpu";
  std::string scene = "pile";  ///< pile-depth-camera, pile-laser or clutter
  int models = 5, instances = 5;
  size_t points = 50000;  ///< target scene size (the scene is rescaled once to get near it)
  int reps = 3, threads = 0, generations = -1;  ///< generations < 0: the detector's default
};

std::string Spec(const Row& r) {
  std::ostringstream s;
  s << r.backend << ':' << r.scene << ':' << r.models << ':' << r.instances << ':' << r.points
    << ':' << r.reps << ':' << r.threads << ':' << r.generations;
  return s.str();
}

Row ParseSpec(const std::string& spec) {
  Row r;
  std::stringstream in(spec);
  std::string f;
  std::vector<std::string> v;
  while (std::getline(in, f, ':')) v.push_back(f);
  if (v.size() != 8)
    Fail(ExitCode::kUsage,
         "--row: expected backend:scene:models:instances:points:reps:threads:gens, got '" + spec +
             "'");
  r.backend = v[0];
  r.scene = v[1];
  r.models = std::stoi(v[2]), r.instances = std::stoi(v[3]);
  r.points = size_t(std::stoul(v[4]));
  r.reps = std::stoi(v[5]), r.threads = std::stoi(v[6]), r.generations = std::stoi(v[7]);
  return r;
}

/// A kB field of /proc/self/status (VmHWM, VmRSS); 0 when unreadable.
long StatusKb(const char* field) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind(field, 0) == 0) return std::atol(line.c_str() + std::strlen(field) + 1);
  return 0;
}

// The child: one row, one result line on stdout.
int RunRow(const std::string& spec) {
  const Row row = ParseSpec(spec);
  fitness::BackendOptions bo;
  if (row.backend == "cpu")
    bo.kind = fitness::BackendKind::kCpu;
  else if (row.backend == "opencl")
    bo.kind = fitness::BackendKind::kOpenCL;
  else if (row.backend == "cuda")
    bo.kind = fitness::BackendKind::kCuda;
  else
    Fail(ExitCode::kUsage, "backend '" + row.backend + "' is not cpu, opencl or cuda");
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
  const scene::Scene sc = MakeDetectScene(row.scene, row.instances, row.points, names);
  const auto truth = detect::testing::TruthObjects(sc.truth);
  const double min_visible = row.scene == "clutter" ? 0.4 : 0.15;
  detect::DetectOptions o;
  o.scene.remove_plane = true;
  o.seed = 1;
  o.threads = row.threads;
  o.propose.device_loop = true;  // GPU rows measure the device loop; CPU rows keep the host loop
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
  std::vector<detect::DetectTiming> times;
  std::vector<double> wall;
  detect::testing::Tally tally;
  uint64_t hash = 0;
  for (int rep = 0; rep < std::max(1, row.reps); ++rep) {
    auto backend = fitness::CreateBackend(bo);
    const double t0 = Now();
    const detect::DetectResult r = detect::Detect(db, sc.cloud, o, *backend);
    wall.push_back(Now() - t0);
    times.push_back(r.timing);
    tally = detect::testing::Evaluate(db, truth, r.detections, min_visible);
    hash = DetectionsHash(r.detections);
  }
  // The stage times of the median run (by wall time).
  std::vector<size_t> order(wall.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return wall[a] < wall[b]; });
  const detect::DetectTiming& t = times[order[order.size() / 2]];
  std::printf(
      "ROW ok %d %zu %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %d %d %d %d "
      "%ld %ld %016llx\n",
      reset ? 1 : 0, sc.cloud.size(), wall[order[order.size() / 2]], wall[order.front()],
      wall[order.back()], t.total_cpu / 1e3, t.prepare_scene / 1e3, t.prepare_models / 1e3,
      t.search / 1e3, t.search_cpu / 1e3, (t.refine - t.select) / 1e3,
      (t.refine_cpu - t.select_cpu) / 1e3, t.select / 1e3, t.select_cpu / 1e3, t.verify_cpu / 1e3,
      tally.found, tally.relevant, tally.detections, tally.false_positives, StatusKb("VmHWM:"),
      rss_before, (unsigned long long)hash);
  return 0;
}

struct Result {
  bool ok = false;
  std::string why;
  size_t points = 0;
  double median = 0, min = 0, max = 0, cpu = 0;
  double prep_scene = 0, prep_models = 0, search = 0, search_cpu = 0, refine = 0, refine_cpu = 0;
  double select = 0, select_cpu = 0, verify_cpu = 0;
  int found = 0, relevant = 0, detections = 0, fps = 0;
  long hwm_kb = 0, before_kb = 0;
  bool reset = false;  ///< hwm_kb is the peak during the detect calls only
  std::string hash;
};

// The parent: runs `exe` (this binary, or the baseline) for one row and parses its line.
Result Spawn(const Row& row, const std::string& exe) {
  Result res;
  const std::string cmd = "'" + exe + "' detect --row " + Spec(row);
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
  in >> reset >> res.points >> res.median >> res.min >> res.max >> res.cpu >> res.prep_scene >>
      res.prep_models >> res.search >> res.search_cpu >> res.refine >> res.refine_cpu >>
      res.select >> res.select_cpu >> res.verify_cpu >> res.found >> res.relevant >>
      res.detections >> res.fps >> res.hwm_kb >> res.before_kb >> res.hash;
  res.ok = bool(in);
  res.reset = reset != 0;
  if (!res.ok) res.why = "unreadable child output";
  return res;
}

std::string SelfExe() {
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  if (n <= 0) Fail(ExitCode::kSoftware, "cannot find /proc/self/exe");
  exe[n] = 0;
  return exe;
}

double OwnMb(const Result& r) { return std::max(0.0, double(r.hwm_kb - r.before_kb) / 1024.0); }

void PrintRow(const Row& row, const char* code, const Result& r, double first_wall,
              double first_cpu) {
  std::printf(
      "| %s | %s | %s | %d | %d | %zu | %.2f (%.2f-%.2f) | %.2f | %.2f | %.2f | %.2f (%.2f) | "
      "%.2f (%.2f) | %.2f | %.2f (%.2f) | %.0f (%.0f)%s | %.0f | %d / %d | %d (%d) | %.2fx | %.2fx "
      "|",
      code, row.backend.c_str(), row.scene.c_str(), row.models, row.instances, r.points, r.median,
      r.min, r.max, r.cpu, r.prep_scene, r.prep_models, r.search, r.search_cpu, r.refine,
      r.refine_cpu, r.verify_cpu, r.select, r.select_cpu, double(r.hwm_kb) / 1024.0,
      double(r.before_kb) / 1024.0, r.reset ? "" : " whole process", OwnMb(r), r.found, r.relevant,
      r.detections, r.fps, r.median / first_wall, r.cpu / first_cpu);
}

int Run(bool quick, const std::vector<std::string>& backends, const std::string& rows_spec,
        int reps, int threads, const std::string& scene, const std::string& baseline) {
  // models:instances:points rows; default: a sweep of each axis around 5 models, 5 instances, 50k
  // points.
  std::string spec = rows_spec;
  if (spec.empty()) {
    if (quick)
      spec = "1:1:3000,2:3:6000";
    else if (scene == "clutter")
      spec =
          "5:5:50000,1:5:50000,3:5:50000,10:5:50000,5:5:12000,5:5:25000,5:5:100000,5:1:50000,5:3:"
          "50000,5:8:50000";
    else
      spec =
          "5:5:60000,1:5:60000,3:5:60000,10:5:60000,5:5:12000,5:5:25000,5:1:60000,5:3:60000,5:8:"
          "60000";
  }
  std::vector<Row> rows;
  std::stringstream ss(spec);
  for (std::string r; std::getline(ss, r, ',');) {
    Row row;
    int m = 0, i = 0;
    long p = 0;
    if (std::sscanf(r.c_str(), "%d:%d:%ld", &m, &i, &p) != 3 || m < 1 || i < 1 || p < 100)
      Fail(ExitCode::kUsage,
           "--rows: '" + r + "' is not models:instances:points (>= 1, >= 1, >= 100)");
    row.models = m, row.instances = i, row.points = size_t(p);
    row.scene = scene;
    row.reps = quick ? 1 : reps;
    row.threads = threads;
    row.generations = quick ? 10 : -1;
    rows.push_back(row);
  }
  const bool pile = scene != "clutter";
  std::printf(
      "## detect: time and peak memory vs models, scene points and instances\n\n"
      "%s Database: the first m built-in models (mallet, ewer, burner, horse, mug, box_book, "
      "box_bar, "
      "box_cereal, box_small, box_cube); support plane removed; %s; median of %d runs per row, "
      "each row in "
      "a fresh process. Wall and CPU (process, every thread) seconds of Detect(); stage columns: "
      "wall "
      "(CPU); verify CPU is the part of refine and select spent verifying. Peak = that process's "
      "VmHWM "
      "during the detect calls (reset after loading the models and making the scene), before = its "
      "RSS "
      "then, detect's own = peak - before.%s\n\n",
      pile ? "Pile (scene::MakePile seed 14, Bullet) of the first 5 built-in models, `instances` "
             "of them, "
             "scanned by the "
             "depth camera (53 616 points with 5 instances) or the laser, cut to at most "
             "`points` by a seeded random subset; found = instances >= 15 % visible with ADD(-S) < "
             "0.1 d."
           : "Seeded clutter (seed 2000) of the database's models; found = instances >= 40 % "
             "visible.",
      threads > 0 ? ("detector and CPU backend on " + std::to_string(threads) + " threads").c_str()
                  : "detector and CPU backend on all cores",
      quick ? 1 : reps,
      baseline.empty() ? ""
                       : " Code `base`: the --baseline binary, run right after `new` on each row.");
  std::printf(
      "| code | backend | scene | models | instances | scene points | wall s (min-max) | CPU s | "
      "prepare scene s | prepare models s | propose s (CPU) | refine s (CPU) | verify CPU s | "
      "select s (CPU) | "
      "peak MB (before) | detect's own MB | found / relevant | detections (FP) | wall vs first row "
      "| "
      "CPU vs first row |%s\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|%s\n",
      baseline.empty() ? "" : " wall vs base | CPU vs base | same detections |",
      baseline.empty() ? "" : "---|---|---|");
  const std::string self = SelfExe();
  double first_wall = 0, first_cpu = 0;
  int rc = 0;
  for (const std::string& b : backends) {
    for (Row row : rows) {
      row.backend = b;
      const Result r = Spawn(row, self);
      if (!r.ok) {
        std::printf("| new | %s | %s | %d | %d | ~%zu | %s |\n", b.c_str(), row.scene.c_str(),
                    row.models, row.instances, row.points, r.why.c_str());
        std::fflush(stdout);
        if (r.why.rfind("unavailable", 0) == 0)
          break;  // the backend's other rows would say the same
        rc = 1;
        continue;
      }
      if (first_wall == 0) first_wall = r.median, first_cpu = std::max(r.cpu, 1e-6);
      PrintRow(row, "new", r, first_wall, first_cpu);
      if (baseline.empty()) {
        std::printf("\n");
        std::fflush(stdout);
        continue;
      }
      const Result base = Spawn(row, baseline);
      if (!base.ok) {
        std::printf(" baseline: %s | | |\n", base.why.c_str());
        std::fflush(stdout);
        continue;
      }
      std::printf(" %.2fx | %.2fx | %s |\n", r.median / base.median,
                  r.cpu / std::max(base.cpu, 1e-6), r.hash == base.hash ? "yes" : "no");
      PrintRow(row, "base", base, first_wall, first_cpu);
      std::printf(" | | |\n");
      std::fflush(stdout);
    }
  }
  return rc;
}

}  // namespace

Table MakeDetectTable() {
  return {
      "detect", [](CLI::App& sub, bool& quick) -> TableRunner {
        auto backends =
            std::make_shared<std::vector<std::string>>(std::vector<std::string>{"cpu", "cuda"});
        auto rows = std::make_shared<std::string>();
        auto reps = std::make_shared<int>(3);
        auto threads = std::make_shared<int>(0);
        auto row = std::make_shared<std::string>();
        auto scene = std::make_shared<std::string>("pile");
        auto baseline = std::make_shared<std::string>();
        sub.add_option("--backends", *backends,
                       "fitness backends (cpu, opencl, cuda); unavailable ones print one row")
            ->delimiter(',')
            ->capture_default_str();
        sub.add_option(
            "--rows", *rows,
            "comma-separated models:instances:points (default: 5:5:60000 and sweeps of each axis)");
        sub.add_option("--reps", *reps, "runs per row (median)")->capture_default_str();
        sub.add_option("--threads", *threads, "detector and CPU backend threads (0 = all cores)")
            ->capture_default_str();
        sub.add_option("--scene", *scene, "pile (depth camera), pile-laser or clutter")
            ->check(CLI::IsMember({"pile", "pile-laser", "clutter"}))
            ->capture_default_str();
        sub.add_option(
               "--baseline", *baseline,
               "another evorec-bench (e.g. built from main): each row also run with it, ratios "
               "and whether the detections are identical")
            ->check(CLI::ExistingFile);
        sub.add_option("--row", *row, "internal: run one row in this process")->group("");
        return [&quick, backends, rows, reps, threads, row, scene, baseline] {
          if (!row->empty()) return RunRow(*row);
          return Run(quick, *backends, *rows, std::max(1, *reps), std::max(0, *threads), *scene,
                     *baseline);
        };
      }};
}

}  // namespace evorec::bench
