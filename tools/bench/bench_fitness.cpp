// The fitness tables of evorec-bench: throughput per backend and strategy over cloud sizes and
// batch sizes, the paper's workload (10 references x 24 particles x 90 generations, ~4k points),
// and the field resolution trade-off; speed-ups are against the single-thread C++ exact path
// measured in the same run (extrapolated from a subset of poses when marked "est.").
#include <algorithm>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <map>
#include <sstream>

#include "bench.h"
#include "core/error.h"

namespace evorec::bench {
namespace {

using fitness::Backend;
using fitness::BackendKind;
using fitness::BackendOptions;
using fitness::PoseQuery;
using fitness::Strategy;

struct Options {
  std::vector<std::string> backends = {"cpu", "opencl", "cuda"};
  std::vector<std::string> strategies = {"exact", "field", "field-tex"};
  std::vector<int> sizes = {1000, 4000, 16000};
  std::vector<int> batches = {24, 240, 4096};
  double budget = 1.0;  // seconds per measured case before extrapolating from a subset
  int threads = 0;
  float voxel = 0;
  bool paper = true, resolution = true, throughput = true, baseline = true;
  unsigned seed = 1;
};

struct Timing {
  double seconds = 0;  // per call of the whole batch
  bool estimated = false;
  int poses_run = 0;
};

BackendKind Kind(const std::string& s) {
  if (s == "cpu") return BackendKind::kCpu;
  if (s == "opencl") return BackendKind::kOpenCL;
  if (s == "cuda") return BackendKind::kCuda;
  Fail(ExitCode::kUsage, "evorec-bench: --backends expects cpu, opencl or cuda, got '" + s + "'");
}

std::unique_ptr<Backend> Make(const std::string& kind, Strategy s, int threads, float voxel, bool texture = false) {
  BackendOptions o;
  o.texture = texture;
  o.kind = Kind(kind);
  o.strategy = s;
  o.threads = threads;
  o.field_voxel = voxel;
  return fitness::CreateBackend(o);
}

double TimeCall(Backend& b, const std::vector<PoseQuery>& q) {
  std::vector<float> f;
  double t0 = Now();
  b.EvaluateTargetCentric(q, f);
  return Now() - t0;
}

/// Times calls of the whole batch, or a prefix of it (extrapolated) when the batch would take
/// longer than `budget`.
Timing Measure(Backend& b, const std::vector<PoseQuery>& all, double budget) {
  const size_t b0 = std::min<size_t>(all.size(), 24);
  std::vector<PoseQuery> probe(all.begin(), all.begin() + b0);
  TimeCall(b, probe);  // warm-up: fields, uploads, kernel loading
  double t0 = TimeCall(b, probe);
  double predicted = t0 * all.size() / b0;
  Timing r;
  if (predicted > budget && all.size() > b0) {
    size_t k = std::clamp<size_t>(static_cast<size_t>(all.size() * budget / predicted), b0, all.size());
    std::vector<PoseQuery> part(all.begin(), all.begin() + k);
    r.seconds = TimeCall(b, part) * all.size() / k;
    r.estimated = k < all.size();
    r.poses_run = static_cast<int>(k);
    return r;
  }
  int reps = std::clamp(static_cast<int>(budget / std::max(predicted, 1e-6)), 3, 200);
  std::vector<double> t;
  TimeCall(b, all);
  for (int i = 0; i < reps; ++i) t.push_back(TimeCall(b, all));
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  r.seconds = t[t.size() / 2];
  r.poses_run = static_cast<int>(all.size());
  return r;
}

/// A reference of n points and a target of n points sampled from the same object, moved.
void MakePair(std::mt19937& rng, int n, Cloud& reference, Cloud& target, Eigen::Matrix3d& R, Eigen::Vector3d& t) {
  Cloud both = RandomObject(rng, 2 * n, 0.2);
  RandomPose(rng, 3.0, 0.2, R, t);
  reference = Cloud{};
  target = Cloud{};
  for (int i = 0; i < n; ++i) {
    reference.points.push_back(both.points[i]);
    reference.normals.push_back(both.normals[i]);
    target.points.push_back((R * both.points[n + i].cast<double>() + t).cast<float>());
  }
}

/// Poses around the truth, as a swarm sees them mid-run.
std::vector<PoseQuery> NearPoses(std::mt19937& rng, int count, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                 int references) {
  std::vector<PoseQuery> q;
  for (int i = 0; i < count; ++i) {
    Eigen::Matrix3d dR;
    Eigen::Vector3d dt;
    RandomPose(rng, 0.3, 0.02, dR, dt);
    q.push_back(Query(dR * R, dR * t + dt, i % references));
  }
  return q;
}

std::string Si(double v) {
  const char* unit[] = {"", "k", "M", "G", "T", "P"};
  int u = 0;
  while (v >= 1000 && u < 5) {
    v /= 1000;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g %s", v, unit[u]);
  return buf;
}

std::vector<std::string> Available(const Options& o) {
  std::vector<std::string> out;
  for (const std::string& b : o.backends) {
    try {
      Make(b, Strategy::kExact, o.threads, o.voxel);
      out.push_back(b);
    } catch (const Error& e) {
      std::printf("backend %s skipped: %s\n", b.c_str(), e.what());
    }
  }
  return out;
}

void ThroughputTables(const Options& o, const std::vector<std::string>& backends) {
  std::mt19937 rng(o.seed);
  // The baseline: single-thread C++ exact seconds per pose, per size (independent of batch).
  std::map<int, std::pair<double, int>> base;
  std::map<int, std::pair<Cloud, Cloud>> clouds;
  std::map<int, std::vector<PoseQuery>> queries;
  int max_batch = *std::max_element(o.batches.begin(), o.batches.end());
  for (int n : o.sizes) {
    Cloud r, t;
    Eigen::Matrix3d R;
    Eigen::Vector3d tr;
    MakePair(rng, n, r, t, R, tr);
    clouds[n] = {r, t};
    queries[n] = NearPoses(rng, max_batch, R, tr, 1);
    if (!o.baseline) continue;
    auto b = Make("cpu", Strategy::kExact, 1, 0);
    b->AddReference(r);
    b->SetTarget(t);
    Timing tm = Measure(*b, std::vector<PoseQuery>(queries[n].begin(), queries[n].begin() + 240), o.budget);
    base[n] = {tm.seconds / 240, tm.poses_run};
  }
  auto speedup = [&](int n, int batch, double seconds) {
    char buf[32] = "-";
    if (base[n].first > 0) std::snprintf(buf, sizeof buf, "%.3gx", base[n].first * batch / seconds);
    return std::string(buf);
  };
  std::printf("\n### Baseline: single-thread C++ exact\n\n| N_T = N_R | s per pose | pairs/s | measured on |\n|---|---|---|---|\n");
  for (int n : o.sizes) {
    if (base[n].first > 0) {
      std::printf("| %d | %.3g | %s | %d poses |\n", n, base[n].first, Si(double(n) * n / base[n].first).c_str(),
                  base[n].second);
    }
  }
  for (const std::string& bk : backends) {
    for (const std::string& st : o.strategies) {
      const bool tex = st == "field-tex";
      if (tex && bk != "cuda") continue;
      Strategy s = st == "exact" ? Strategy::kExact : Strategy::kField;
      std::string device;
      std::ostringstream rows;
      for (int n : o.sizes) {
        auto b = Make(bk, s, o.threads, o.voxel, tex);
        device = b->device();
        b->AddReference(clouds[n].first);
        b->SetTarget(clouds[n].second);
        for (int batch : o.batches) {
          std::vector<PoseQuery> q(queries[n].begin(), queries[n].begin() + batch);
          Timing tm = Measure(*b, q, o.budget);
          double evals = s == Strategy::kField ? double(batch) * n : double(batch) * n * n;
          char line[400];
          std::snprintf(line, sizeof line, "| %d | %d | %.4g | %s | %s | %s | %s%s |\n", n, batch, 1e3 * tm.seconds,
                        Si(batch / tm.seconds).c_str(), Si(evals / tm.seconds).c_str(),
                        speedup(n, batch, tm.seconds).c_str(), tm.estimated ? "est. from " : "",
                        tm.estimated ? (std::to_string(tm.poses_run) + " poses").c_str() : "");
          rows << line;
        }
        if (s == Strategy::kField) {
          rows << "| " << n << " | field memory | " << Si(double(b->ReferenceField(0).bytes)) << "B | | | | |\n";
        }
      }
      std::printf("\n### %s / %s on %s\n\n| N_T = N_R | batch | ms per call | poses/s | %s/s | speed-up vs 1-thread C++ exact | note |\n|---|---|---|---|---|---|---|\n%s",
                  bk.c_str(), st.c_str(), device.c_str(), s == Strategy::kField ? "lookups" : "point pairs",
                  rows.str().c_str());
      std::fflush(stdout);
    }
  }
}

void PaperWorkload(const Options& o, const std::vector<std::string>& backends) {
  const int kRefs = 10, kParticles = 24, kGenerations = 90;
  std::mt19937 rng(o.seed + 7);
  std::vector<Cloud> refs;
  std::uniform_int_distribution<int> count(3900, 4200);
  std::uniform_real_distribution<double> size(0.12, 0.25);
  for (int i = 0; i < kRefs; ++i) refs.push_back(RandomObject(rng, count(rng), size(rng)));
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  RandomPose(rng, 3.0, 0.2, R, t);
  Cloud target;
  Cloud sample = RandomObject(rng, 4096, 0.2);
  for (const auto& p : sample.points) target.points.push_back((R * p.cast<double>() + t).cast<float>());
  std::vector<std::vector<PoseQuery>> gens;
  for (int g = 0; g < kGenerations; ++g) gens.push_back(NearPoses(rng, kRefs * kParticles, R, t, kRefs));

  struct Row {
    std::string name;
    double setup = 0, total = 0;
    int gens_run = 0;
    size_t bytes = 0;
    double one_call = 0, cpu = 0;
    bool one_call_est = false;
  };
  auto run = [&](const std::string& bk, Strategy s, int threads, bool tex = false) {
    Row r;
    auto b = Make(bk, s, threads, o.voxel, tex);
    r.name = bk + " / " + (tex ? "field-tex" : s == Strategy::kField ? "field" : "exact") + " on " + b->device();
    double t0 = Now();
    for (const Cloud& c : refs) b->AddReference(c);
    b->SetTarget(target);
    std::vector<float> f;
    b->EvaluateTargetCentric({gens[0][0]}, f);  // fields, uploads, kernel loading
    r.setup = Now() - t0;
    b->EvaluateTargetCentric(gens[0], f);       // warm-up of a full generation
    double budget = 10 * o.budget;
    t0 = Now();
    std::clock_t c0 = std::clock();
    for (int g = 0; g < kGenerations; ++g) {
      b->EvaluateTargetCentric(gens[g], f);
      r.gens_run = g + 1;
      if (Now() - t0 > budget && g + 1 < kGenerations) break;
    }
    r.total = (Now() - t0) * kGenerations / r.gens_run;
    r.cpu = double(std::clock() - c0) / CLOCKS_PER_SEC * kGenerations / r.gens_run;
    r.bytes = b->DeviceBytes();
    if (threads != 1) {  // the kernels alone: every generation's poses in one call
      std::vector<PoseQuery> all;
      for (const auto& g : gens) all.insert(all.end(), g.begin(), g.end());
      Timing tm = Measure(*b, all, 2 * o.budget);
      r.one_call = tm.seconds;
      r.one_call_est = tm.estimated;
    }
    return r;
  };
  Row base;
  std::vector<Row> rows;
  if (o.baseline) {
    base = run("cpu", Strategy::kExact, 1);
    base.name = "cpu / exact, 1 thread (baseline)";
    rows.push_back(base);
  }
  for (const std::string& bk : backends) {
    for (const std::string& st : o.strategies) {
      if (st == "field-tex" && bk != "cuda") continue;
      rows.push_back(run(bk, st == "exact" ? Strategy::kExact : Strategy::kField, o.threads, st == "field-tex"));
    }
  }
  std::printf("\n### Paper workload: %d references x %d particles x %d generations (~4k points each, %d poses per call)\n"
              "(process CPU s: CPU time of all threads during the 90 calls; on a shared machine wall time / CPU time\n"
              "shows the contention)\n\n",
              kRefs, kParticles, kGenerations, kRefs * kParticles);
  std::printf("| backend / strategy | setup ms (fields, upload) | workload ms (90 calls) | ms per generation | speed-up | process CPU s | all poses in one call, ms | device bytes | note |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    std::string note = r.gens_run < kGenerations ? "est. from " + std::to_string(r.gens_run) + " generations" : "";
    if (r.one_call_est) note += (note.empty() ? "" : "; ") + std::string("one call est. from a subset");
    char one[32] = "-";
    if (r.one_call > 0) std::snprintf(one, sizeof one, "%.4g", 1e3 * r.one_call);
    char speed[32] = "-";
    if (base.total > 0) std::snprintf(speed, sizeof speed, "%.3gx", base.total / r.total);
    std::printf("| %s | %.1f | %.4g | %.4g | %s | %.3g | %s | %s | %s |\n", r.name.c_str(), 1e3 * r.setup, 1e3 * r.total,
                1e3 * r.total / kGenerations, speed, r.cpu, one, Si(double(r.bytes)).c_str(), note.c_str());
  }
  std::fflush(stdout);
}

void ResolutionTable(const Options& o) {
  std::mt19937 rng(o.seed + 13);
  Cloud r, t;
  Eigen::Matrix3d R;
  Eigen::Vector3d tr;
  MakePair(rng, 4000, r, t, R, tr);
  std::vector<PoseQuery> q = NearPoses(rng, 240, R, tr, 1);
  auto exact = Make("cpu", Strategy::kExact, o.threads, 0);
  exact->AddReference(r);
  exact->SetTarget(t);
  std::vector<float> fe, ff;
  exact->EvaluateTargetCentric(q, fe);
  Bounds bounds = ComputeBounds(r.points);
  double longest = bounds.Extent().maxCoeff();
  std::printf("\n### Field resolution (4k-point reference ~0.2 m, 240 poses near the truth, C++ backend)\n\n");
  std::printf("| samples on longest side | voxel mm | memory | build ms | mean rel. error vs exact | pose pairs ranked as exact |\n|---|---|---|---|---|---|\n");
  for (int samples : {32, 64, 96, 128, 192}) {
    float voxel = static_cast<float>(longest * 1.2 / (samples - 1));
    auto b = Make("cpu", Strategy::kField, o.threads, voxel);
    b->AddReference(r);
    b->SetTarget(t);
    double t0 = Now();
    b->EvaluateTargetCentric({q[0]}, ff);
    double build = Now() - t0;
    b->EvaluateTargetCentric(q, ff);
    double err = 0;
    long agree = 0, pairs = 0;
    for (size_t i = 0; i < q.size(); ++i) {
      err += std::abs(ff[i] - fe[i]) / fe[i];
      for (size_t j = i + 1; j < q.size(); ++j) {
        ++pairs;
        agree += (ff[i] < ff[j]) == (fe[i] < fe[j]);
      }
    }
    std::printf("| %d | %.2f | %s | %.0f | %.3g | %.4f |\n", samples, 1e3 * voxel, (Si(double(b->ReferenceField(0).bytes)) + "B").c_str(),
                1e3 * build, err / q.size(), double(agree) / pairs);
  }
  std::fflush(stdout);
}

}  // namespace

Table MakeFitnessTable() {
  auto options = std::make_shared<Options>();
  return {"fitness", [options](CLI::App& sub, bool& quick) -> TableRunner {
            Options& o = *options;
            sub.add_option("--backends", o.backends, "backends to time (cpu, opencl, cuda)")->delimiter(',');
            sub.add_option("--strategies", o.strategies, "exact, field, field-tex (CUDA: field through 3-D textures)")->delimiter(',');
            sub.add_option("--sizes", o.sizes, "points per cloud (N_T = N_R)")->delimiter(',');
            sub.add_option("--batches", o.batches, "poses per call")->delimiter(',');
            sub.add_option("--budget", o.budget, "seconds per case before extrapolating from a subset");
            sub.add_option("--threads", o.threads, "CPU threads of the cpu backend (0 = all)");
            sub.add_option("--voxel", o.voxel, "field voxel in metres (0 = default)");
            sub.add_option("--seed", o.seed, "random seed of the synthetic clouds");
            sub.add_flag("!--no-paper", o.paper, "skip the paper-workload table");
            sub.add_flag("!--no-resolution", o.resolution, "skip the field-resolution table");
            sub.add_flag("!--no-throughput", o.throughput, "skip the throughput tables");
            sub.add_flag("!--no-baseline", o.baseline, "skip the single-thread C++ baseline (no speed-ups)");
            return [options, &quick]() {
              Options o = *options;
              if (quick) {
                o.sizes = {1000, 4000};
                o.batches = {24, 240};
                o.budget = std::min(o.budget, 0.2);
                o.resolution = false;
              }
              std::vector<std::string> backends = Available(o);
              if (o.throughput) ThroughputTables(o, backends);
              if (o.paper) PaperWorkload(o, backends);
              if (o.resolution) ResolutionTable(o);
              return 0;
            };
          }};
}

}  // namespace evorec::bench
