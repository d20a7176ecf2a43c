// The multi-object, multi-instance detector: many PSO/DE swarms per model, seeded at the
// scene's clusters and evaluated in one batched reference-centric fitness call per
// generation; hypotheses are refined by ICP, verified (visibility, occlusion, free space),
// resolved across models and explained away until nothing more passes.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"
#include "fitness/backend.h"
#include "io/model_db.h"
#include "optim/optimizer.h"

namespace evorec::detect {

/// What an external hypothesis generator sees each round, in the detector's working frame (the
/// scene centred on its centroid): the scene points no accepted detection explains yet, the
/// sensor position, and every model centred on its centroid (verification sample, with normals).
struct GeneratorInput {
  const std::vector<Point>* rest = nullptr;
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  std::vector<const Cloud*> models;  ///< index = model index in the database: verification sample
  std::vector<const Cloud*> full;    ///< the same models, every point, centred (with normals)
  std::vector<double> diameters;
  double tau = 0.0;       ///< verification truncation (m)
  double spacing = 0.0;   ///< median scene point spacing (m)
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< the working frame's origin in the scene's frame
  std::vector<Eigen::Vector3d> centroids;            ///< each model's centroid in its file frame
  int round = 0;
};
/// One pose hypothesis: centred model `model` -> working-frame scene.
struct PoseHypothesis {
  int model = 0;
  Pose pose;
};
/// Replaces the swarms (the FPFH baseline): hypotheses best first; the detector refines,
/// verifies and selects them exactly as it does the swarms' best poses.
using HypothesisGenerator = std::function<std::vector<PoseHypothesis>(const GeneratorInput&)>;

struct DetectOptions {
  // Preprocessing.
  double max_range = 0.0;       ///< drop points farther than this from the viewpoint (m); 0 = 1 km from the scene's median point
  std::optional<Bounds> crop;   ///< keep only points inside this box
  double voxel = 0.0;           ///< voxel-grid downsampling edge (m); 0 = off
  bool remove_plane = false;    ///< remove the dominant (support) plane by RANSAC
  double plane_threshold = 0.0; ///< RANSAC inlier distance (m); 0 = from tau and the point spacing
  bool sor = false;             ///< statistical outlier removal
  std::optional<Eigen::Vector3d> viewpoint;  ///< sensor position; default the cloud's, else the origin
  // Search.
  optim::Params search = DefaultSearch();  ///< per-swarm optimizer parameters (seed is overridden)
  int swarms_per_seed = 3;      ///< independent swarms per (model, seed position)
  int max_seeds_per_cluster = 32;  ///< grid seeds per (model, cluster) for clusters larger than the model
  double tau = 0.0;             ///< robust truncation (m); 0 = 5 % of the median model diameter, >= 2.5 x the scene spacing
  double search_tau_factor = 2.5;  ///< the swarms' truncation is this times tau (wider basins)
  size_t search_points = 200;   ///< model points the swarms evaluate
  size_t verify_points = 1500;  ///< model points verification and ICP use
  // Acceptance.
  double min_score = 0.7;            ///< score threshold in [0, 1]
  double min_inlier_fraction = 0.55; ///< inliers / expected visible points
  double min_expected_fraction = 0.2;///< expected (visible, unoccluded) / visible points
  size_t min_inliers = 25;           ///< absolute evidence floor
  double max_overlap = 0.3;          ///< shared scene points / the smaller set above which two hypotheses conflict
  double clutter_radius_tau = 2.5;   ///< clutter probe radius, in units of tau (0 = off)
  double clutter_weight = 1.0;       ///< score penalty per unexplained nearby scene point, relative to explained ones
  /// Unexplained nearby points / explained ones above which a hypothesis is rejected (a small
  /// box on a face or the head of a larger object). 0.12: chosen on the even scenes of
  /// detect_experiment, checked on the odd ones (docs/results/detect.md).
  double max_clutter_fraction = 0.12;
  int max_instances = 0;        ///< 0 = no limit
  int max_rounds = 2;           ///< explain-away rounds
  double min_cluster_fraction = 0.35;  ///< a model is not seeded on clusters smaller than this fraction of its diameter
  int spin_steps = 11;          ///< turns tried about each principal axis of a well-placed hypothesis (0 = off)
  int spin_candidates = 3;      ///< best turns (by the search objective) refined by ICP and verified
  double spin_margin = 0.05;    ///< a turn is a candidate when its objective is at most this worse than the pose's
  int slide_steps = 6;          ///< shifts tried each way along each principal axis, up to 0.75 x the model radius (0 = off)
  bool axis_proposals = false;  ///< also propose each model with its principal axes along a model-sized cluster's
  bool polish = false;          ///< fine ICP with the verification model before the thresholds (near misses)
  bool icp = true;              ///< refine hypotheses with point-to-point ICP
  bool free_space = true;       ///< use occlusion and free-space reasoning when the sensor is known
  double time_budget_ms = 0.0;  ///< 0 = none
  uint64_t seed = 1;
  HypothesisGenerator generator;  ///< when set, replaces the swarm search (see HypothesisGenerator)
  std::string generator_name;     ///< reported as the method, e.g. "fpfh-gc"
  bool keep_rejected = false;     ///< fill DetectResult::rejected with every refined hypothesis (diagnostics)
  /// CPU threads for the per-hypothesis refinement (ICP, verification, turns); 0 = all cores.
  /// The detections do not depend on it: each hypothesis is refined on its own and the
  /// results are merged in a fixed order (the selection and explain-away stay sequential).
  int threads = 0;

  static optim::Params DefaultSearch();
};

/// One accepted (or candidate) hypothesis; the pose maps model file coordinates to scene ones.
struct Detection {
  int model_index = -1;
  std::string model;
  Pose pose;
  double score = 0.0;
  double fitness = 0.0;          ///< mean truncated squared distance (m^2)
  double inlier_fraction = 0.0;
  double rmse = 0.0;             ///< m
  size_t inliers = 0;
  size_t free_space = 0;         ///< model points seen through (free-space violations)
  double clutter_fraction = 0.0; ///< unexplained nearby scene points / explained ones
  std::vector<int> scene_points; ///< indices into DetectResult::scene it explains
  int round = 0;                 ///< explain-away round that produced it
  /// Why it is not a detection: "" (accepted), "screen" (under 40 % inliers with the sparse
  /// model), "thresholds" (score, inlier fraction, evidence or expected fraction too low),
  /// "conflict" (shares too many points with a better hypothesis in its round), "final-conflict"
  /// (the same in the final selection over all rounds), "limit" (--max-instances).
  std::string rejected;
};

struct DetectTiming {
  double prepare = 0, search = 0, refine = 0, total = 0;  ///< milliseconds (wall)
  double refine_cpu = 0;  ///< CPU time of the refine stage, every thread (ms)
};

struct DetectResult {
  std::vector<Detection> detections;  ///< accepted, best first
  std::vector<Detection> candidates;  ///< the best rejected hypotheses, best first (at most 10)
  std::vector<Detection> rejected;    ///< with DetectOptions::keep_rejected: every rejected hypothesis
  optim::Status status = optim::Status::kOk;
  Cloud scene;                        ///< the preprocessed scene the detections index
  DropCounts dropped;                 ///< non-finite input points
  size_t dropped_range = 0;           ///< beyond max_range
  double tau = 0.0;                   ///< the truncation used
  bool sensor_known = false;          ///< occlusion / free-space reasoning was on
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

/// Checks option values; throws Error(kUsage) naming the option and value.
void ValidateOptions(const DetectOptions& options);

}  // namespace evorec::detect
