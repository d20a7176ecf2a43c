// One experiment run (a seeded target, one method, one configuration) and the pool that runs
// many of them: each worker owns single-threaded backends, so runs never share mutable state.
#pragma once
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "eval/eval.h"
#include "fitness/backend.h"
#include "io/model_db.h"
#include "scene/target.h"

namespace evorec::experiments {

/// What one run does; fields that a method does not use are ignored.
struct Job {
  std::string experiment;        ///< fig3, fig4, fig5, fig7, success
  std::string method;            ///< pso-global, pso-ring, de, fpfh (SAC-IA) or fpfh-prerejective
  std::string config = "paper";  ///< "paper" (1 swarm, no ICP) or "evorec" (restarts + ICP)
  std::string condition = "clean";  ///< label of the degradation
  double noise = 0.0;               ///< uniform half-range (m)
  double occlusion = 0.0;           ///< fraction removed (the slab's top along z, or the ray cut's)
  scene::OcclusionModel occlusion_model = scene::OcclusionModel::kSlab;
  int model = 0;                    ///< index of the target's model in the built-in set
  bool all_references = false;      ///< recognize among all ten models (else the target's own only)
  int generations = 90;             ///< evolutionary methods
  int particles = 24;
  int swarms = 1;
  bool refine = false;              ///< ICP on the exact fitness after the search
  int fpfh_iterations = 0;          ///< consensus hypotheses; 0 = the baseline's default
  int fpfh_icp = 50;                ///< ICP iterations of the baseline
  uint64_t target_seed = 1;         ///< pose, samples and noise of the target
  uint64_t search_seed = 1;         ///< the method's own random stream
  double budget = 0;                ///< the x value of fig4 (generations or hypotheses)
  size_t target_points = 4000;      ///< surface samples of the target before degradation
  size_t max_target_points = 4000;  ///< the recognizer subsamples the target to this
  size_t search_target_points = 0;  ///< target points the search uses (0 = max_target_points)
  double field_voxel = 0;           ///< distance-field voxel (m); 0 = the backend's default
  int field_samples = 0;            ///< with field_voxel 0: samples along a model's longest side
  /// Fitness backend of the evolutionary methods: cpu (one thread per worker), or cuda (every
  /// worker's backend on the one GPU), which makes the recognition experiment affordable.
  fitness::BackendKind backend = fitness::BackendKind::kCpu;
  /// With cuda: the whole search on the card (RecognizerOptions::device_loop).
  bool device_loop = false;
};

/// One CSV row.
struct Row {
  Job job;
  std::string model;       ///< the target's model
  std::string recognized;  ///< the winner ("none" when the baseline found no hypothesis)
  bool correct = false;
  double re_deg = 0;      ///< RE up to the model's symmetries (mallet, boxes)
  double re_raw_deg = 0;  ///< RE against the generator's rotation itself
  double te_m = 0, add_m = 0, adds_m = 0, diameter_m = 0;
  bool symmetric = false;
  bool pose_ok = false;  ///< RE < 5 deg and TE < 5 mm, or ADD-S < 0.1 d for symmetric models
  double fitness = 0;    ///< exact target-centric fitness of the winner (m^2)
  /// Exact target-centric fitness of the true model at the true pose (m^2), over the same
  /// subsample: above `fitness` with the wrong pose, the objective (not the search) failed.
  double truth_fitness = 0;
  /// The view check's score (recognize::UnexplainedFraction, the recognizer's tau from the
  /// truth's fitness) of the true model at the estimated and at the true pose: when the
  /// estimate is wrong yet beats the truth on both fitness and view, the data cannot tell them.
  double unexplained = 0, truth_unexplained = 0;
  /// Poses the recognizer reported as equally good as its answer (RecognizeResult::ambiguous).
  size_t ambiguous = 0;
  /// evorec eval's criteria on the answer (candidates[0] and its alternatives): ADD(-S) < 0.1 d
  /// with the right model, and that or an alternative within it when flagged ambiguous.
  bool add_ok = false, aware_ok = false;
  /// BOP's average recalls of this one target (eval::ArJson): the fraction of thresholds met,
  /// seen by eval's camera for generated targets (eval/target_view.h).
  double ar_vsd = 0, ar_mssd = 0, ar_mspd = 0, ar = 0;
  double time_ms = 0;  ///< the recognition call alone (target generation excluded)
  int generations = 0;
  std::string status = "ok";
};

/// The built-in set as a database and as scene models (same order), sampled once.
struct ModelSet {
  io::ModelDatabase db;                           ///< 4000 surface samples per model, with normals
  std::vector<scene::SceneModel> scene;           ///< meshes for the target generator
  std::vector<std::vector<Point>> metric_points;  ///< <= 1000 model points for ADD/ADD-S
  eval::ModelMap eval;  ///< the same models as evorec eval sees them (meshes, symmetries)
};
ModelSet MakeModelSet(size_t points_per_model);

/// Runs `jobs` on `workers` threads; rows come back in job order. FPFH runs repeat exactly only
/// with one worker (PCL's consensus draws from the process-wide std::rand).
/// `done` (may be empty) is called after each finished run with (finished, total). No job
/// starts after `deadline`: the rows of the jobs finished by then come back, in job order.
std::vector<Row> RunJobs(
    const ModelSet& models, const std::vector<Job>& jobs, int workers,
    const std::function<void(size_t, size_t)>& done = {},
    std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max());

/// Evaluates one pose per reference so that lazily built distance fields exist before timing.
void WarmUp(fitness::Backend& backend, int references);

/// CSV header and row text (no trailing newline).
std::string CsvHeader();
std::string CsvLine(const Row& row);

}  // namespace evorec::experiments
