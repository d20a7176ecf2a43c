// evorec-bench resident-batch: many recognitions' searches in flight (issue 18 item 4). K targets,
// each a 1000-point view of one of 10 references moved at random, searched at the paper's budget
// (10 references x 1 swarm x 24 particles x 90 generations): one search after another (SetTarget
// + Run, what a recognition does today) against one Engine::RunBatch over all K (every
// generation of every search in one launch). Same engine, same run; the ratio is batch over
// sequential, and "same bests" says whether every swarm's best came out identical.
#include <algorithm>
#include <cstdio>

#include "bench.h"
#include "optim/encoding.h"
#include "resident/resident.h"

namespace evorec::bench {
namespace {

struct Setup {
  std::vector<Cloud> refs, targets;
  std::vector<int> truth;  // the reference each target was made of
};

Setup MakeSetup(int n_refs, int target_points, int n_targets, unsigned seed) {
  std::mt19937 rng(seed);
  Setup s;
  for (int r = 0; r < n_refs; ++r) s.refs.push_back(RandomObject(rng, 4 * target_points, 0.1));
  for (int k = 0; k < n_targets; ++k) {
    const int r = k % n_refs;
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    RandomPose(rng, 3.0, 0.05, R, t);
    Cloud target;
    for (int i = 0; i < target_points; ++i) {
      const Point& p = s.refs[size_t(r)].points[size_t(i) * 4];
      target.points.push_back((R * p.cast<double>() + t).cast<float>());
    }
    s.targets.push_back(std::move(target));
    s.truth.push_back(r);
  }
  return s;
}

resident::BatchSearch OneSwarmEach(int n_refs, int target, uint64_t seed) {
  resident::BatchSearch b;
  b.target = target;
  b.seed = seed;
  for (int r = 0; r < n_refs; ++r) {
    b.boxes.push_back(optim::RigidBox(0.1));
    b.swarm_reference.push_back(r);
  }
  return b;
}

// Reference of the lowest best among the n swarms from `first` on (one per reference).
int Winner(const std::vector<optim::SwarmResult>& swarms, size_t first, size_t n) {
  size_t best = first;
  for (size_t s = first; s < first + n; ++s)
    if (swarms[s].best_f < swarms[best].best_f) best = s;
  return int(best - first);
}

int Run(bool quick, int reps, bool many_on_cpu) {
  const std::vector<int> counts = quick ? std::vector<int>{1, 4} : std::vector<int>{1, 8, 64, 256};
  const int refs = quick ? 3 : 10, points = quick ? 250 : 1000;
  const Setup setup = MakeSetup(refs, points, counts.back(), 11);
  optim::Params p = optim::Params::Defaults(optim::Method::kPsoGlobal);
  p.population = 24;
  p.generations = quick ? 20 : 90;
  std::printf(
      "\n### Many searches in flight: K recognitions' searches (%d refs x 1 x 24 x %d, %d target "
      "points)\n\n",
      refs, p.generations, points);
  std::printf(
      "| engine | K | sequential ms | batch ms | sequential searches/s | batch searches/s | ratio "
      "| same bests | right reference |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (resident::DeviceKind kind : {resident::DeviceKind::kCuda, resident::DeviceKind::kOpenCL}) {
    if (!resident::EngineAvailable(kind)) continue;
    std::vector<std::pair<std::string, resident::EngineOptions>> variants;
    resident::EngineOptions o;
    o.kind = kind;
    variants.push_back({kind == resident::DeviceKind::kCuda ? "cuda" : "opencl", o});
    if (kind == resident::DeviceKind::kCuda) {
      o.texture = o.texture_half = true;  // what the recognizer's device loop uses
      variants.push_back({"cuda texture half", o});
    }
    const bool cpu_device = kind == resident::DeviceKind::kOpenCL &&
                            !resident::EngineAvailable(resident::DeviceKind::kCuda);
    for (const auto& [label, opts] : variants) {
      std::unique_ptr<resident::Engine> e = resident::CreateEngine(opts);
      for (const Cloud& r : setup.refs) e->AddReference(r);
      for (int k : counts) {
        if (cpu_device && k > 8 && !many_on_cpu) continue;
        const std::vector<Cloud> targets(setup.targets.begin(), setup.targets.begin() + k);
        std::vector<resident::BatchSearch> searches;
        for (int i = 0; i < k; ++i) searches.push_back(OneSwarmEach(refs, i, 1000 + uint64_t(i)));
        std::vector<double> seq_ms, batch_ms;
        std::vector<optim::SwarmResult> seq, batch;
        for (int rep = 0; rep <= reps; ++rep) {  // rep 0 warms up (fields, uploads, graphs)
          seq.clear();
          double t0 = Now();
          for (int i = 0; i < k; ++i) {
            e->SetTarget(targets[size_t(i)]);
            optim::Params own = p;
            own.seed = searches[size_t(i)].seed;
            const resident::ResidentResult one =
                e->Run(own, searches[size_t(i)].boxes, searches[size_t(i)].swarm_reference);
            seq.insert(seq.end(), one.swarms.begin(), one.swarms.end());
          }
          const double t1 = Now();
          e->SetBatchTargets(targets);
          batch = e->RunBatch(p, searches).swarms;
          const double t2 = Now();
          if (rep > 0) {
            seq_ms.push_back((t1 - t0) * 1e3);
            batch_ms.push_back((t2 - t1) * 1e3);
          }
        }
        std::sort(seq_ms.begin(), seq_ms.end());
        std::sort(batch_ms.begin(), batch_ms.end());
        const double s_ms = seq_ms[seq_ms.size() / 2], b_ms = batch_ms[batch_ms.size() / 2];
        bool same = seq.size() == batch.size();
        for (size_t s = 0; same && s < seq.size(); ++s) same = seq[s].best_f == batch[s].best_f;
        int right = 0;
        for (int i = 0; i < k; ++i)
          right += Winner(batch, size_t(i * refs), size_t(refs)) == setup.truth[size_t(i)];
        std::printf("| %s | %d | %.2f | %.2f | %.3g | %.3g | %.2fx | %s | %d/%d |\n", label.c_str(),
                    k, s_ms, b_ms, k / (s_ms / 1e3), k / (b_ms / 1e3), s_ms / b_ms,
                    same ? "yes" : "no", right, k);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}

}  // namespace

Table MakeResidentBatchTable() {
  Table t;
  t.name = "resident-batch";
  t.attach = [](CLI::App& sub, bool& quick) -> TableRunner {
    auto reps = std::make_shared<int>(3);
    auto many = std::make_shared<bool>(false);
    sub.add_option("--reps", *reps, "timed runs per row (median), after one warm-up")
        ->check(CLI::Range(1, 100));
    sub.add_flag("--many-on-cpu", *many, "also run K > 8 on an OpenCL CPU device (minutes)");
    return [&quick, reps, many] { return Run(quick, *reps, *many); };
  };
  return t;
}

}  // namespace evorec::bench
