// The GPU-resident search: a whole PSO / DE run over many references and swarms stays on the
// device (one update+fitness launch per generation, bests reduced there, CUDA graph replay);
// only the final bests come back. Same random stream and update math as optim::Optimize.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "device/kind.h"
#include "fitness/backend.h"
#include "optim/optimizer.h"

namespace evorec::resident {

/// The fitness backends' kind (kCpu has no device loop).
using DeviceKind = device::Kind;

/// How an engine is created.
struct EngineOptions {
  DeviceKind kind = DeviceKind::kAuto;  ///< auto: CUDA if a GPU is present, else OpenCL
  int device_index = 0;                 ///< device ordinal within the chosen API
  float field_voxel = 0.0f;             ///< reference field resolution (m); 0: fitness' default
  int threads = 0;                      ///< CPU threads for building fields; 0 = all
  /// fused: one launch per generation (the last block of a swarm steps it); split: eval and step
  /// launches; auto: CUDA textures split, otherwise fused while a generation fits about two
  /// waves of blocks, else split (OpenCL on a CPU: per-particle eval, split).
  enum class Launch { kAuto, kFused, kSplit } launch = Launch::kAuto;
  bool graph = true;                    ///< CUDA: capture the run once and replay it as a graph
  /// CUDA: lookups through 3-D textures (hardware trilinear: 8-bit weights, so fitness values
  /// differ from the portable sample by up to ~1/256 of a voxel's value spread).
  bool texture = false;
  /// CUDA textures: fields stored as 16-bit floats in units of the voxel's square (half the
  /// bytes, so ten references' 128^3 fields fit an H100's L2; ~5e-4 relative rounding).
  bool texture_half = false;
  /// CUDA textures, split launch: target chunks per eval block (0 = auto: 8 when a generation
  /// spans more than eight waves of blocks, else 2).
  int tex_merge = 0;
  /// OpenCL: one work-item per particle over all target points (no fused launch); auto = on
  /// for CPU devices, where it vectorizes across particles instead of synchronizing blocks.
  enum class Rows { kAuto, kOn, kOff } rows = Rows::kAuto;
};

/// What a run returns: one SwarmResult per box (best_x, best_f, generations, history).
struct ResidentResult {
  std::vector<optim::SwarmResult> swarms;  ///< in box order; search_best_f = best_f (no polish)
  int generations = 0;                     ///< lockstep generations run (the longest swarm)
  uint64_t evaluations = 0;                ///< poses evaluated (stopped swarms not counted)
  double wall_ms = 0;                      ///< host wall time of the run, staging to results
  std::vector<optim::Vec> population;      ///< keep_population: the last evaluated points
  std::vector<double> population_f;        ///< keep_population: their fitness
};

/// One search of a batch (Engine::RunBatch): its swarms' boxes and references, the batch target
/// it fits and its seed.
struct BatchSearch {
  std::vector<optim::Box> boxes;
  std::vector<int> swarm_reference;  ///< per box
  int target = 0;                    ///< index into the clouds of Engine::SetBatchTargets
  uint64_t seed = 0;
};

/// The device loop on a fitness backend's device context, over the references, target and
/// fields uploaded there (target-centric field fitness, or a fitness::SceneObjective).
class Engine {
 public:
  virtual ~Engine() = default;
  virtual std::string name() const = 0;    ///< "cuda" or "opencl"
  virtual std::string device() const = 0;  ///< device name
  /// Uploads a reference cloud to the backend (points only); returns its index.
  virtual int AddReference(const Cloud& reference) = 0;
  /// Sets the backend's target, the cloud the references are fitted to.
  virtual void SetTarget(const Cloud& target) = 0;
  /// Runs params over boxes; swarm s fits reference swarm_reference[s]. keep_population also
  /// returns the last generation's points and values (for tests). With `scene`, the swarms
  /// minimise that reference-centric objective over the target's field (the detector's) instead
  /// of the target-centric fitness.
  virtual ResidentResult Run(const optim::Params& params, const std::vector<optim::Box>& boxes,
                             const std::vector<int>& swarm_reference, bool keep_population = false,
                             const fitness::SceneObjective* scene = nullptr) = 0;
  /// Uploads the clouds a batch's searches fit (BatchSearch::target indexes them), replacing the
  /// previous batch's; the target of SetTarget stays.
  virtual void SetBatchTargets(const std::vector<Cloud>& targets) = 0;
  /// Several target-centric searches in one run, every generation of all of them in one launch
  /// (many recognitions in flight): search k gives what Run(params with seed = searches[k].seed,
  /// its boxes, its references) gives with its batch target as the target, bit for bit where the
  /// launch shape is chosen alike (CUDA textures merge more chunks per block on large grids: the
  /// same values to within float rounding). Swarms come back search after search; params.seed
  /// is not used.
  virtual ResidentResult RunBatch(const optim::Params& params,
                                  const std::vector<BatchSearch>& searches) = 0;
  /// Bytes held on the device (the backend's clouds and fields, swarm state).
  virtual size_t DeviceBytes() const = 0;
};

/// The device loop on `backend` (a cuda or opencl one, which must outlive the engine), sharing
/// its context and uploaded clouds and fields: references added to either are the other's, and
/// SetTarget sets the backend's target. options.kind, device_index, field_voxel and threads are
/// the backend's. Throws Error(kUnavailable) for a backend without a device loop (cpu).
std::unique_ptr<Engine> CreateEngine(fitness::Backend& backend, const EngineOptions& options,
                                     std::string* note = nullptr);
/// A stand-alone engine over a backend of its own (fields built on the host); auto tries CUDA
/// then OpenCL. Throws Error(kUnavailable) when none (or the named one) is usable; `note` says
/// which was picked.
std::unique_ptr<Engine> CreateEngine(const EngineOptions& options, std::string* note = nullptr);
/// Whether `kind` has a usable device in this build and machine; `why` says why not.
bool EngineAvailable(DeviceKind kind, std::string* why = nullptr);
/// Whether the device loop can run `params` (no polish, no time budget); `why` says why not.
bool Supports(const optim::Params& params, std::string* why = nullptr);

/// RunResident(engine, ...) == engine.Run(...): the whole search on the device.
inline ResidentResult RunResident(Engine& engine, const optim::Params& params,
                                  const std::vector<optim::Box>& boxes,
                                  const std::vector<int>& swarm_reference) {
  return engine.Run(params, boxes, swarm_reference);
}

}  // namespace evorec::resident
