// The device loop on src/resident's public API, and the factory that picks it or the host loop.
// The only #ifdef EVOREC_HAVE_RESIDENT above src/resident lives here.
#include <algorithm>
#include <limits>

#include "core/error.h"
#include "optim/encoding.h"
#include "search/pose_search.h"
#ifdef EVOREC_HAVE_RESIDENT
#include "search/device_search.h"
#endif

namespace evorec::search {
namespace {

#ifdef EVOREC_HAVE_RESIDENT
// The engine runs on the backend's device context over the clouds and fields uploaded there, so
// the caller's exact ranking on the backend sees the same references and target.
class DeviceSearch final : public PoseSearch {
 public:
  explicit DeviceSearch(std::unique_ptr<resident::Engine> engine, fitness::Backend* backend)
      : engine_(std::move(engine)), host_(backend ? CreateHostSearch(*backend) : nullptr) {}
  std::string name() const override { return "device"; }
  int AddReference(const Cloud& reference) override {
    Cloud points;
    points.points = reference.points;
    return engine_->AddReference(points);
  }
  void SetTarget(const Cloud& target) override { engine_->SetTarget(target); }
  std::vector<SearchResult> RunBatch(const SearchRequest& r, const std::vector<Cloud>& targets,
                                     const std::vector<uint64_t>& seeds) override {
    if (r.objective || r.scene || seeds.size() != targets.size())
      return PoseSearch::RunBatch(r, targets, seeds);
    std::vector<resident::BatchSearch> searches(targets.size());
    for (size_t k = 0; k < targets.size(); ++k)
      searches[k] = {r.boxes, r.swarm_reference, int(k), seeds[k]};
    std::vector<Cloud> points(targets.size());
    for (size_t k = 0; k < targets.size(); ++k) points[k].points = targets[k].points;
    engine_->SetBatchTargets(points);
    optim::Params params = r.params;
    params.time_budget_ms = 0;
    resident::ResidentResult dev = engine_->RunBatch(params, searches);
    std::vector<SearchResult> out(targets.size());
    for (size_t k = 0; k < targets.size(); ++k) {
      SearchResult& one = out[k];
      const auto first = dev.swarms.begin() + long(k * r.boxes.size());
      one.run.swarms.assign(first, first + long(r.boxes.size()));
      for (const optim::SwarmResult& s : one.run.swarms) {
        one.run.generations = std::max(one.run.generations, s.generations);
        one.run.evaluations += uint64_t(s.generations + 1) * uint64_t(params.population);
        one.best.push_back(optim::DecodeRigid(s.best_x));
      }
      one.run.fitness_calls = 1;
      one.device_loop = true;
      one.wall_ms = dev.wall_ms / double(targets.size());  // the batch's time, shared
    }
    return out;
  }
  SearchResult Run(const SearchRequest& r) override {
    if (r.objective && !r.scene) {  // the device runs the target-centric and scene objectives
      if (!host_) Fail(ExitCode::kUsage, "device search: a custom objective needs a backend");
      return host_->Run(r);
    }
    optim::Params params = r.params;
    params.time_budget_ms = 0;  // the device runs its generations (CreatePoseSearch checked it)
    resident::ResidentResult dev =
        engine_->Run(params, r.boxes, r.swarm_reference, false, r.scene ? &*r.scene : nullptr);
    SearchResult out;
    out.run.swarms = std::move(dev.swarms);
    out.run.generations = dev.generations;
    out.run.evaluations = dev.evaluations;
    out.run.fitness_calls = 1;
    out.device_loop = true;
    out.wall_ms = dev.wall_ms;
    for (const optim::SwarmResult& s : out.run.swarms) out.best.push_back(optim::DecodeRigid(s.best_x));
    if (r.progress) {
      double best = std::numeric_limits<double>::infinity();
      for (const optim::SwarmResult& s : out.run.swarms) best = std::min(best, s.best_f);
      r.progress(out.run.generations, best);
    }
    return out;
  }

 private:
  std::unique_ptr<resident::Engine> engine_;
  std::unique_ptr<PoseSearch> host_;  // custom objectives
};

// The engine on `backend`, or null with the reason in `why`.
std::unique_ptr<resident::Engine> EngineFor(fitness::Backend& backend, const optim::Params& params,
                                            std::string* why) {
  const fitness::BackendKind kind = backend.kind();
  std::string reason;
  if (backend.strategy() != fitness::Strategy::kField || kind == fitness::BackendKind::kCpu ||
      !resident::Supports(params, &reason)) {
    *why = "device loop needs a cuda or opencl backend with the field strategy" +
           (reason.empty() ? std::string() : " and a search it can run (" + reason + ")") +
           "; using the host loop";
    return nullptr;
  }
  try {
    resident::EngineOptions eo;
    eo.texture = kind == fitness::BackendKind::kCuda;  // measured faster; ranking is exact anyway
    eo.texture_half = eo.texture;
    return resident::CreateEngine(backend, eo);
  } catch (const Error& e) {
    *why = std::string("device loop unavailable, using the host loop: ") + e.what();
    return nullptr;
  }
}
#endif

}  // namespace

#ifdef EVOREC_HAVE_RESIDENT
std::unique_ptr<PoseSearch> CreateDeviceSearch(fitness::Backend* backend,
                                               const resident::EngineOptions& options) {
  if (backend)
    return std::make_unique<DeviceSearch>(resident::CreateEngine(*backend, options), backend);
  return std::make_unique<DeviceSearch>(resident::CreateEngine(options), nullptr);
}
#endif

std::unique_ptr<PoseSearch> CreatePoseSearch(fitness::Backend& backend,
                                             const PoseSearchOptions& options, std::string* note) {
  std::string why;
  if (options.device_loop) {
#ifdef EVOREC_HAVE_RESIDENT
    if (std::unique_ptr<resident::Engine> engine = EngineFor(backend, options.params, &why))
      return std::make_unique<DeviceSearch>(std::move(engine), &backend);
#else
    why = "device loop not built (no resident layer); using the host loop";
#endif
  }
  if (note) *note = why;
  return CreateHostSearch(backend);
}

}  // namespace evorec::search
