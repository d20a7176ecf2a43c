// The host loop: optim::Optimize with every generation's poses evaluated on the backend.
#include <algorithm>
#include <chrono>
#include <limits>

#include "core/error.h"
#include "core/interrupt.h"
#include "optim/encoding.h"
#include "search/pose_search.h"

namespace evorec::search {
namespace {

class HostSearch final : public PoseSearch {
 public:
  explicit HostSearch(fitness::Backend& backend) : backend_(backend) {}
  std::string name() const override { return "host"; }
  int AddReference(const Cloud& reference) override { return backend_.AddReference(reference); }
  void SetTarget(const Cloud& target) override { backend_.SetTarget(target); }

  SearchResult Run(const SearchRequest& r) override {
    SearchResult out;
    const auto t0 = std::chrono::steady_clock::now();
    if (r.objective || r.scene)
      out.run = optim::Optimize(r.params, r.boxes, SwarmBatch(r), r.progress);
    else
      out.run = optim::Optimize(r.params, r.boxes, TargetCentricBatch(r), r.progress);
    out.wall_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    out.best.reserve(out.run.swarms.size());
    for (const optim::SwarmResult& s : out.run.swarms)
      out.best.push_back(optim::DecodeRigid(s.best_x));
    return out;
  }

 private:
  // Rows of the batch are box-major, `population` per box.
  optim::BatchFitness TargetCentricBatch(const SearchRequest& r) {
    const size_t pop = size_t(std::max(1, r.params.population));
    return [this, &r, pop](const std::vector<optim::Vec>& x, std::vector<double>& f) {
      queries_.resize(x.size());
      for (size_t i = 0; i < x.size(); ++i) {
        // Decoding millions of poses takes a second: SIGINT/SIGTERM discards the batch (the
        // optimizer sees the flag and stops).
        if (i % 4096 == 0 && Interrupted()) {
          f.assign(x.size(), std::numeric_limits<double>::infinity());
          return;
        }
        queries_[i] = fitness::QueryFor(r.swarm_reference[i / pop], optim::DecodeRigid(x[i]));
      }
      backend_.EvaluateTargetCentric(queries_, values_);
      f.assign(values_.begin(), values_.end());
    };
  }
  // The rows of the swarms still running, each with its swarm's index.
  optim::SwarmBatchFitness SwarmBatch(const SearchRequest& r) {
    return [this, &r](const std::vector<optim::Vec>& x, const std::vector<int>& swarm,
                      std::vector<double>& f) {
      queries_.resize(x.size());
      for (size_t i = 0; i < x.size(); ++i)
        queries_[i] =
            fitness::QueryFor(r.swarm_reference[size_t(swarm[i])], optim::DecodeRigid(x[i]));
      if (r.objective)
        r.objective(queries_, swarm, f);
      else
        Scene(*r.scene, f);
    };
  }
  // fitness::SceneObjective of queries_ (each query's reference gives N_R).
  void Scene(const fitness::SceneObjective& scene, std::vector<double>& f) {
    backend_.EvaluateReferenceCentric(queries_, scene.options, values_, inliers_);
    f.resize(queries_.size());
    for (size_t k = 0; k < queries_.size(); ++k) {
      const double n = double(backend_.ReferencePoints(queries_[k].reference));
      f[k] = double(values_[k]) / scene.divisor - double(inliers_[k]) / n;
    }
  }

  fitness::Backend& backend_;
  std::vector<fitness::PoseQuery> queries_;
  std::vector<float> values_;
  std::vector<uint32_t> inliers_;
};

}  // namespace

std::vector<SearchResult> PoseSearch::RunBatch(const SearchRequest& request,
                                               const std::vector<Cloud>& targets,
                                               const std::vector<uint64_t>& seeds) {
  if (seeds.size() != targets.size())
    Fail(ExitCode::kSoftware, "search: one seed per target expected, got " +
                                  std::to_string(seeds.size()) + " for " +
                                  std::to_string(targets.size()) + " targets");
  std::vector<SearchResult> out;
  SearchRequest own = request;
  for (size_t k = 0; k < targets.size(); ++k) {
    SetTarget(targets[k]);
    own.params.seed = seeds[k];
    out.push_back(Run(own));
  }
  return out;
}

std::unique_ptr<PoseSearch> CreateHostSearch(fitness::Backend& backend) {
  return std::make_unique<HostSearch>(backend);
}

}  // namespace evorec::search
