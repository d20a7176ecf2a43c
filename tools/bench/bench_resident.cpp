// The device-loop tables of evorec-bench: the card's ceilings (device-to-device copy, trilinear
// gathers, texture lookups) measured in the same run; the host loop (optim::Optimize over each
// fitness backend, one round trip per generation) against the device loop (kernels_cl/search.cl)
// on the paper's workload (10 references x 24 particles x 90 generations, ~4k points) and the
// large one (10 x 16 swarms x 64 x 200). Times are end to end: clouds already uploaded, poses on
// the host; median of --reps runs after one warm-up (fields, uploads, graph capture).
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <sstream>

#include "bench.h"
#include "ceilings.h"
#include "core/error.h"
#include "optim/encoding.h"
#include "resident/resident.h"
#include "search/device_search.h"

namespace evorec::bench {
namespace {

struct Workload {
  std::string name;
  int refs, swarms, population, generations;
  int target_points = 0;       ///< a subsample of the target (0 = all of it)
  bool new_target = false;     ///< SetTarget before every run, as each Recognize() does
};

struct Scenario {
  std::vector<Cloud> refs;
  Cloud target;
};

Scenario MakeScenario(int n_refs, int points, unsigned seed) {
  std::mt19937 rng(seed);
  Scenario s;
  for (int r = 0; r < n_refs; ++r) s.refs.push_back(RandomObject(rng, points, 0.1));
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  RandomPose(rng, 3.0, 0.05, R, t);  // the target: reference 0 moved by (R, t)
  for (const Point& p : s.refs[0].points) s.target.points.push_back((R * p.cast<double>() + t).cast<float>());
  return s;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Row {
  std::string workload, path;
  double ms = 0, cpu_s = 0, poses = 0, lookups = 0, best0 = 0;
  bool ref0_wins = false;
};

void Print(const Row& r, const Ceilings& c) {
  const double s = r.ms / 1e3;
  char gather[32] = "n/a", tex[32] = "n/a";
  if (c.gather_coherent_glookups > 0)
    std::snprintf(gather, sizeof gather, "%.0f %%", 100 * r.lookups / s / 1e9 / c.gather_coherent_glookups);
  if (c.texture_coherent_glookups > 0)
    std::snprintf(tex, sizeof tex, "%.0f %%", 100 * r.lookups / s / 1e9 / c.texture_coherent_glookups);
  std::printf("| %s | %s | %.3f | %.3f | %.3g | %.3g | %s | %s | %.3g | %s |\n", r.workload.c_str(), r.path.c_str(), r.ms, r.cpu_s,
              r.poses / s, r.lookups / s, gather, tex, r.best0, r.ref0_wins ? "yes" : "no");
  std::fflush(stdout);
}

/// Best fitness of reference 0 and whether reference 0 has the lowest best.
template <typename Swarms>
void Score(const Swarms& swarms, int per_ref, Row& row) {
  std::vector<double> best;
  for (size_t s = 0; s < swarms.size(); ++s) {
    if (s % per_ref == 0) best.push_back(1e300);
    best.back() = std::min(best.back(), swarms[s].best_f);
  }
  row.best0 = best[0];
  row.ref0_wins = std::min_element(best.begin(), best.end()) == best.begin();
}

int RunTables(bool quick, int reps, bool large_on_cpu, const std::vector<std::string>& hosts, bool ceilings) {
  Ceilings c;
  std::string why;
  const bool have_cuda = resident::EngineAvailable(resident::DeviceKind::kCuda, &why);
#ifdef EVOREC_HAVE_CUDA
  if (ceilings && have_cuda) {
    c = MeasureCudaCeilings(0);
    std::printf("\n### Ceilings of the card (same run)\n\n| test | value |\n|---|---|\n");
    std::printf("| device-to-device copy (read + write) | %.0f GB/s |\n", c.copy_gbs);
    std::printf("| trilinear gather, 8 loads, 128^3 float field, random points | %.1f G lookups/s |\n", c.gather_glookups);
    std::printf("| same, each warp on neighbouring voxels (coherent) | %.1f G lookups/s |\n", c.gather_coherent_glookups);
    std::printf("| trilinear 3-D texture, 128^3 float, random points | %.1f G lookups/s |\n", c.texture_glookups);
    std::printf("| same, coherent | %.1f G lookups/s |\n", c.texture_coherent_glookups);
    std::printf("\n(%s)\n", c.detail.c_str());
  }
#endif
  // "recognition": the recognizer's device search (4 swarms per reference over a 1000-point
  // subsample of the target, which is set anew for every recognition).
  std::vector<Workload> loads = {{"paper 10x1x24x90", 10, 1, 24, 90},
                                 {"large 10x16x64x200", 10, 16, 64, 200},
                                 {"recognition 10x4x24x90, 1000 pts, new target", 10, 4, 24, 90, 1000, true}};
  if (quick) loads = {{"quick 3x1x24x20", 3, 1, 24, 20}};
  const int points = quick ? 1000 : 4000;
  const Scenario sc = MakeScenario(10, points, 7);
  std::printf("\n### Host loop vs device loop (%d target points, %d per reference)\n\n", int(sc.target.size()), points);
  std::printf("| workload | path | ms | process CPU s | poses/s | lookups/s | of coherent gather | of coherent texture | best F ref 0 (m^2) | ref 0 wins |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Workload& w : loads) {
    Cloud target = sc.target;
    if (w.target_points > 0 && size_t(w.target_points) < target.size()) {
      const double step = double(target.size()) / w.target_points;
      target.points.clear();
      for (int i = 0; i < w.target_points; ++i) target.points.push_back(sc.target.points[size_t(i * step)]);
    }
    std::vector<optim::Box> boxes(size_t(w.refs) * w.swarms, optim::RigidBox(0.1));
    std::vector<int> ref;
    for (int r = 0; r < w.refs; ++r) ref.insert(ref.end(), w.swarms, r);
    optim::Params p = optim::Params::Defaults(optim::Method::kPsoGlobal);
    p.population = w.population;
    p.generations = w.generations;
    const double poses = double(boxes.size()) * w.population * (w.generations + 1);
    const double lookups = poses * double(target.size());
    const bool big = w.refs * w.swarms * w.population > 1000;
    // Device loop on every engine there is.
    for (resident::DeviceKind kind : {resident::DeviceKind::kCuda, resident::DeviceKind::kOpenCL}) {
      if (!resident::EngineAvailable(kind)) continue;
      const bool cpu_device = kind == resident::DeviceKind::kOpenCL && !have_cuda;
      if (big && cpu_device && !large_on_cpu) continue;
      std::vector<std::pair<std::string, resident::EngineOptions>> variants;
      resident::EngineOptions o;
      o.kind = kind;
      using L = resident::EngineOptions::Launch;
      if (kind == resident::DeviceKind::kCuda) {
        for (int tex = 0; tex < 3; ++tex) {
          o.texture = tex > 0;
          o.texture_half = tex == 2;
          const char* what = tex == 0 ? "" : tex == 1 ? " texture" : " texture half";
          o.launch = L::kFused;
          variants.push_back({std::string("fused graph") + what, o});
          o.launch = L::kSplit;
          variants.push_back({std::string("split graph") + what, o});
        }
        o.texture = o.texture_half = true;
        o.launch = L::kSplit;
        for (int merge : {1, 2, 4, 8}) {  // auto is 2 on the paper workload, 8 on the large one
          o.tex_merge = merge;
          variants.push_back({"split graph texture half merge " + std::to_string(merge), o});
        }
        o.tex_merge = 0;
        o.texture = o.texture_half = false;
        o.launch = L::kAuto;
        o.graph = false;
        variants.push_back({"auto stream (no graph)", o});
      } else {
        o.rows = resident::EngineOptions::Rows::kOn;
        variants.push_back({"per-particle eval", o});
        o.rows = resident::EngineOptions::Rows::kOff;
        o.launch = L::kFused;
        variants.push_back({"block eval fused", o});
        o.launch = L::kSplit;
        variants.push_back({"block eval split", o});
      }
      for (const auto& [label, o] : variants) {
        std::unique_ptr<search::PoseSearch> e = search::CreateDeviceSearch(nullptr, o);
        for (const Cloud& r : sc.refs) e->AddReference(r);
        e->SetTarget(target);
        Row row{w.name, std::string("device ") +
                            (kind == resident::DeviceKind::kCuda ? "cuda" : "opencl") + " " +
                            label};
        search::SearchRequest request{p, boxes, ref, {}, {}, {}};
        search::SearchResult res = e->Run(request);  // warm-up
        std::vector<double> ms, cpu;
        for (int i = 0; i < (big && cpu_device ? 1 : reps); ++i) {
          request.params.seed = 1 + i;
          const double t0 = Now();
          const std::clock_t c0 = std::clock();
          if (w.new_target) e->SetTarget(target);
          res = e->Run(request);
          cpu.push_back(double(std::clock() - c0) / CLOCKS_PER_SEC);
          ms.push_back(w.new_target ? (Now() - t0) * 1e3 : res.wall_ms);
        }
        row.ms = Median(ms);
        row.cpu_s = Median(cpu);
        row.poses = poses;
        row.lookups = lookups;
        Score(res.run.swarms, w.swarms, row);
        Print(row, c);
      }
    }
    // Host loop over each fitness backend (one fitness call and round trip per generation).
    for (const std::string& h : hosts) {
      // cpu-portable: the C++ backend without its AVX2 field loop, the baseline of that loop.
      if (h != "cpu" && h != "cpu-portable" && h != "opencl" && h != "cuda") continue;  // e.g. "none"
      fitness::BackendOptions bo;
      bo.kind = h == "cpu" || h == "cpu-portable" ? fitness::BackendKind::kCpu
                : h == "opencl"                   ? fitness::BackendKind::kOpenCL
                                                  : fitness::BackendKind::kCuda;
      bo.simd = h != "cpu-portable";
      bo.strategy = fitness::Strategy::kField;
      std::unique_ptr<fitness::Backend> b;
      try {
        b = fitness::CreateBackend(bo);
      } catch (const Error&) {
        continue;
      }
      if (big && b->name() != "cuda" && !large_on_cpu) continue;
      const std::unique_ptr<search::PoseSearch> host = search::CreateHostSearch(*b);
      for (const Cloud& r : sc.refs) host->AddReference(r);
      host->SetTarget(target);
      search::SearchRequest request{p, boxes, ref, {}, {}, {}};
      Row row{w.name, "host loop + " + b->name() + " field" + (bo.simd ? "" : " (portable loop)")};
      search::SearchResult res = host->Run(request);  // warm-up (fields)
      std::vector<double> ms, cpu;
      for (int i = 0; i < (big ? 1 : std::min(reps, 3)); ++i) {
        request.params.seed = 1 + i;
        const double t0 = Now();
        const std::clock_t c0 = std::clock();
        res = host->Run(request);
        cpu.push_back(double(std::clock() - c0) / CLOCKS_PER_SEC);
        ms.push_back((Now() - t0) * 1e3);
      }
      row.ms = Median(ms);
      row.cpu_s = Median(cpu);
      row.poses = poses;
      row.lookups = lookups;
      Score(res.run.swarms, w.swarms, row);
      Print(row, c);
    }
  }
  return 0;
}

}  // namespace

Table MakeResidentTable() {
  Table t;
  t.name = "resident";
  t.attach = [](CLI::App& sub, bool& quick) -> TableRunner {
    auto reps = std::make_shared<int>(7);
    auto large = std::make_shared<bool>(false);
    auto no_ceilings = std::make_shared<bool>(false);
    auto hosts = std::make_shared<std::vector<std::string>>(std::vector<std::string>{"cpu-portable", "cpu", "opencl", "cuda"});
    sub.add_option("--reps", *reps, "timed runs per row (median)");
    sub.add_flag("--large-on-cpu", *large, "also run the large workload on CPU engines (minutes)");
    sub.add_flag("--no-ceilings", *no_ceilings, "skip the card's ceiling tests");
    sub.add_option("--host-backends", *hosts, "fitness backends for the host-loop rows (none: no host rows)");
    return [&quick, reps, large, no_ceilings, hosts] {
      return RunTables(quick, *reps, *large, *hosts, !*no_ceilings);
    };
  };
  return t;
}

}  // namespace evorec::bench
