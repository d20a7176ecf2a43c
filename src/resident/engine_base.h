// Internal: the host half every engine shares: clouds and fields packed by fitness::Layout, a
// run's inputs flattened into the arrays kernels_cl/search.cl reads, and the results unpacked.
#pragma once
#include <string>
#include <vector>

#include "fitness/layout.h"
#include "resident/resident.h"

namespace evorec::resident {

/// A run's inputs in kernel layout (real values in double; an engine may narrow them).
struct HostRun {
  int swarms = 0, population = 0, generations = 0, chunks = 0;
  std::vector<int> cfg;        ///< EVOREC_CFG_* (kernels_cl/search.cl)
  std::vector<double> coef;    ///< EVOREC_COEF_*
  std::vector<int> ref;        ///< reference of each swarm
  std::vector<double> lo, hi;  ///< swarms x 6
  std::vector<int> per;        ///< swarms x 6
  std::vector<evorec_job> tmpl;  ///< one job per reference (geometry; the pose comes per particle)
  bool keep_population = false;
  size_t particles() const { return size_t(swarms) * population; }
  size_t blocks() const { return particles() * chunks; }
};

/// What an engine reads back (real values widened to double).
struct RawResult {
  std::vector<double> res_x, res_f, hist;  ///< swarms x 6, swarms, swarms x (generations + 1)
  std::vector<int> gens_run;               ///< last generation each swarm absorbed
  std::vector<double> cand;                ///< keep_population: particles x 6
  std::vector<float> partial;              ///< keep_population: particles x chunks
};

class EngineBase : public Engine {
 public:
  explicit EngineBase(const EngineOptions& options)
      : options_(options), layout_(options.field_voxel, options.threads) {}
  int AddReference(const Cloud& reference) override { return layout_.AddReference(reference); }
  void SetTarget(const Cloud& target) override { layout_.SetTarget(target); }
  ResidentResult Run(const optim::Params& params, const std::vector<optim::Box>& boxes,
                     const std::vector<int>& swarm_reference, bool keep_population) override;

 protected:
  /// Uploads what changed in layout_, runs the whole search, fills out.
  virtual void Execute(const HostRun& run, RawResult& out) = 0;
  EngineOptions options_;
  fitness::Layout layout_;

 private:
  HostRun Prepare(const optim::Params& params, const std::vector<optim::Box>& boxes,
                  const std::vector<int>& swarm_reference, bool keep_population);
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
