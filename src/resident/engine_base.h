// Internal: the host half every engine shares: clouds and fields packed by fitness::Layout, a
// run's inputs flattened into the arrays kernels_cl/search.cl reads, and the results unpacked.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "fitness/backend_base.h"
#include "resident/resident.h"

namespace evorec::resident {

/// A run's inputs in kernel layout (real values in double; an engine may narrow them).
struct HostRun {
  int swarms = 0, population = 0, generations = 0, chunks = 0;
  std::vector<int> cfg;        ///< EVOREC_CFG_* (kernels_cl/search.cl)
  std::vector<double> coef;    ///< EVOREC_COEF_*
  std::vector<int> ref;        ///< job (tmpl index) of each swarm
  std::vector<double> lo, hi;  ///< swarms x 6
  std::vector<int> per;        ///< swarms x 6
  std::vector<int> rng;        ///< swarms x 3: the stream (seed low, seed high, swarm) it draws
  /// One job per reference (geometry; the pose comes per particle), or per (batch target,
  /// reference), target-major; swarm s's job is tmpl[ref[s]], its field references' job
  /// ref[s] % references.
  std::vector<evorec_job> tmpl;
  int references = 0;
  bool keep_population = false;
  /// The scene objective: reference points posed forward into the target's field, partials of
  /// EVOREC_PARTIAL floats (sum, counted, inliers) per block instead of one.
  bool scene = false;
  /// The most blocks one of the run's searches has alone (swarms x population x its target's
  /// chunks): launch choices that change rounding follow it, so a batched search rounds as alone.
  size_t search_blocks = 0;
  size_t particles() const { return size_t(swarms) * population; }
  size_t blocks() const { return particles() * chunks; }
  size_t partial_floats() const { return blocks() * (scene ? EVOREC_PARTIAL : 1); }
};

/// What an engine reads back (real values widened to double).
struct RawResult {
  std::vector<double> res_x, res_f, hist;  ///< swarms x 6, swarms, swarms x (generations + 1)
  std::vector<int> gens_run;               ///< last generation each swarm absorbed
  std::vector<double> cand;                ///< keep_population: particles x 6
  std::vector<float> partial;              ///< keep_population: HostRun::partial_floats()
};

/// An engine runs on a fitness backend's device context over the clouds and fields uploaded
/// there (references, target): AddReference and SetTarget are the backend's.
class EngineBase : public Engine {
 public:
  /// Over `backend` (not owned), or over `owned` when that is given.
  EngineBase(const EngineOptions& options, fitness::BackendBase& backend,
             std::unique_ptr<fitness::Backend> owned)
      : options_(options), owned_(std::move(owned)), backend_(backend) {}
  int AddReference(const Cloud& reference) override { return backend_.AddReference(reference); }
  void SetTarget(const Cloud& target) override { backend_.SetTarget(target); }
  void SetBatchTargets(const std::vector<Cloud>& targets) override {
    backend_.SetBatchTargets(targets);
  }
  ResidentResult Run(const optim::Params& params, const std::vector<optim::Box>& boxes,
                     const std::vector<int>& swarm_reference, bool keep_population,
                     const fitness::SceneObjective* scene) override;
  ResidentResult RunBatch(const optim::Params& params,
                          const std::vector<BatchSearch>& searches) override;

 protected:
  /// Has the backend upload what changed, runs the whole search, fills out.
  virtual void Execute(const HostRun& run, RawResult& out) = 0;
  const fitness::Layout& layout() const { return backend_.layout(); }
  EngineOptions options_;

 private:
  // The backend a stand-alone engine made for itself (a base member: it outlives the derived
  // engine's device buffers, which live in its context).
  std::unique_ptr<fitness::Backend> owned_;

 protected:
  fitness::BackendBase& backend_;

 private:
  /// batch: the searches fit batch targets (else the target; searches[k].target unused).
  HostRun Prepare(const optim::Params& params, const std::vector<BatchSearch>& searches, bool batch,
                  bool keep_population, const fitness::SceneObjective* scene);
  ResidentResult RunPrepared(const HostRun& run);
};

/// Offsets of sub-arrays packed into one allocation, each aligned to 256 bytes.
class Arena {
 public:
  size_t Add(size_t bytes) {
    size_t at = (total_ + 255) / 256 * 256;
    total_ = at + bytes;
    return at;
  }
  size_t total() const { return total_; }

 private:
  size_t total_ = 0;
};

}  // namespace evorec::resident
