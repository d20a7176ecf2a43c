// One interface for the rigid-pose search that recognize, detect and the benchmarks run: swarms
// over boxes of the rigid encoding, swarm s fitting reference swarm_reference[s]; the best pose
// of every swarm comes back decoded. Two implementations behind CreatePoseSearch: the host loop
// (optim::Optimize; each generation's poses -> fitness::QueryFor -> the backend) and the device
// loop (src/resident: the whole run on the card, only the bests come back).
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"
#include "fitness/backend.h"
#include "optim/optimizer.h"

namespace evorec::search {

/// A custom objective (host loop only; the device loop runs SearchRequest::scene): the value f[k]
/// of pose query k, which belongs to swarm swarm[k] (running swarms only, as
/// optim::SwarmBatchFitness); lower is better. Without one the search minimises the backend's
/// target-centric fitness.
using Objective = std::function<void(const std::vector<fitness::PoseQuery>& queries,
                                     const std::vector<int>& swarm, std::vector<double>& f)>;

struct SearchRequest {
  optim::Params params;
  std::vector<optim::Box> boxes;     ///< one per swarm (rigid encoding: optim::RigidBox)
  std::vector<int> swarm_reference;  ///< per box: the reference its swarm fits
  Objective objective;               ///< empty: target-centric fitness (or `scene`)
  optim::Progress progress;          ///< host loop: every generation; device loop: once, at the end
  /// The reference-centric objective over the target (the detector's). The device loop runs it
  /// on the device (and then ignores `objective`); the host loop runs it when `objective` is
  /// empty, so a caller may pass its own host version of it as `objective`.
  std::optional<fitness::SceneObjective> scene;
};

struct SearchResult {
  optim::RunResult run;      ///< per box: best_x, best_f, ...; status, generations, evaluations
  std::vector<Pose> best;    ///< per box: optim::DecodeRigid(run.swarms[s].best_x)
  bool device_loop = false;  ///< the run stayed on the device
  double wall_ms = 0;        ///< host wall time of the run
};

class PoseSearch {
 public:
  virtual ~PoseSearch() = default;
  virtual std::string name() const = 0;  ///< "host" or "device"
  /// Uploads a reference to the backend (the device loop's engine shares it); returns its index.
  virtual int AddReference(const Cloud& reference) = 0;
  /// Sets the backend's target, the cloud the search fits.
  virtual void SetTarget(const Cloud& target) = 0;
  virtual SearchResult Run(const SearchRequest& request) = 0;
  /// Target-centric searches of several targets (many recognitions in flight): result k is what
  /// SetTarget(targets[k]) and Run(request with params.seed = seeds[k]) give. The device loop
  /// runs them all in one batch (resident::Engine::RunBatch); this default, one after another.
  /// Which target is set afterwards is unspecified (SetTarget before the next Run).
  virtual std::vector<SearchResult> RunBatch(const SearchRequest& request,
                                             const std::vector<Cloud>& targets,
                                             const std::vector<uint64_t>& seeds);
};

struct PoseSearchOptions {
  /// Run on the device (src/resident) when the build has it, the backend is cuda or opencl with
  /// the field strategy, and the search's params allow it (no polish, no time budget); else the
  /// host loop, with the reason in CreatePoseSearch's `note`.
  bool device_loop = false;
  /// The params the searches will use (checked for the device loop).
  optim::Params params = optim::Params::Defaults(optim::Method::kPsoGlobal);
};

/// The host loop over `backend`, or the device loop where `options` asks for it and it can run;
/// `note` (when not null) gets why the device loop was not used (empty when it is, or was not
/// asked for). `backend` must outlive the search.
std::unique_ptr<PoseSearch> CreatePoseSearch(fitness::Backend& backend,
                                             const PoseSearchOptions& options,
                                             std::string* note = nullptr);

/// The host loop itself (what CreatePoseSearch returns without the device loop).
std::unique_ptr<PoseSearch> CreateHostSearch(fitness::Backend& backend);

}  // namespace evorec::search
