// The multi-object, multi-instance detector, a pipeline of named stages (src/detect/stages.h):
// prepare the scene and the models, then per explain-away round propose poses (many PSO/DE
// swarms per model seeded at the scene's clusters, one batched fitness call per generation, or
// an external generator), refine them (ICP, turns, shifts), verify them (visibility,
// occlusion, free space, clutter) and select across models, until nothing more passes.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"
#include "detect/options.h"
#include "fitness/backend.h"
#include "io/model_db.h"
#include "optim/optimizer.h"

namespace evorec::detect {

/// One accepted (or candidate) hypothesis; the pose maps model file coordinates to scene ones.
struct Detection {
  int model_index = -1;
  std::string model;
  Pose pose;
  double score = 0.0;
  double fitness = 0.0;  ///< mean truncated squared distance (m^2)
  double inlier_fraction = 0.0;
  double rmse = 0.0;  ///< m
  size_t inliers = 0;
  size_t free_space = 0;          ///< model points seen through (free-space violations)
  double clutter_fraction = 0.0;  ///< unexplained nearby scene points / explained ones
  std::vector<int> scene_points;  ///< indices into DetectResult::scene it explains
  int round = 0;  ///< explain-away round that produced it (SelectOptions::max_rounds: compete)
  /// Why it is not a detection: "" (accepted), "screen" (under 40 % inliers with the sparse
  /// model), "thresholds" (score, inlier fraction, evidence or expected fraction too low),
  /// "conflict" (shares too many points with a better hypothesis in its round), "final-conflict"
  /// (the same in the final selection over all rounds), "limit" (--max-instances), "turn" (a
  /// turn of a refined hypothesis that verified worse than the pose kept; keep_rejected only).
  std::string rejected;
};

/// Where the time went, per stage. Wall milliseconds, and process CPU milliseconds (every
/// thread) for the stages that run on several; verify_cpu is the part of refine and select
/// spent in verification (summed over the threads that verified).
struct DetectTiming {
  double prepare = 0, search = 0, refine = 0, total = 0;     ///< prepare = scene + models
  double prepare_scene = 0, prepare_models = 0, select = 0;  ///< select is inside refine
  double refine_cpu = 0;  ///< CPU time of the refine stage with select, every thread (ms)
  double search_cpu = 0, select_cpu = 0, verify_cpu = 0, total_cpu = 0;
  double generator_cpu = 0;  ///< the part of search_cpu spent in ProposeOptions::generator (ms)
  double compete_cpu = 0;    ///< the compete stage, proposals to selection (ms; CompeteOptions)
};

struct DetectResult {
  std::vector<Detection> detections;  ///< accepted, best first
  std::vector<Detection> candidates;  ///< the best rejected hypotheses, best first (at most 10)
  std::vector<Detection>
      rejected;  ///< with DetectOptions::keep_rejected: every rejected hypothesis
  optim::Status status = optim::Status::kOk;
  Cloud scene;                ///< the preprocessed scene the detections index
  DropCounts dropped;         ///< non-finite input points
  size_t dropped_range = 0;   ///< beyond max_range
  size_t dropped_flying = 0;  ///< flying pixels of an organized input (SceneOptions)
  double tau = 0.0;           ///< the truncation used
  bool sensor_known = false;  ///< occlusion / free-space reasoning was on
  int rounds = 0, swarms = 0, generations = 0;
  uint64_t evaluations = 0;
  DetectTiming timing;
  std::vector<std::string> warnings;
};

/// Called after every generation: (round, generation, best fitness).
using DetectProgress = std::function<void(int round, int generation, double best)>;

/// Finds every instance of every model of `db` in `scene`. Throws Error(kUsage) for bad options.
DetectResult Detect(const io::ModelDatabase& db, const Cloud& scene, const DetectOptions& options,
                    fitness::Backend& backend, const DetectProgress& progress = {});

}  // namespace evorec::detect
