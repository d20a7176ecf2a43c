// The detector's options, one struct per pipeline stage (prepare scene, prepare models,
// propose, refine, verify, select); lengths in metres.
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"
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
  double tau = 0.0;      ///< verification truncation (m)
  double spacing = 0.0;  ///< median scene point spacing (m)
  /// the working frame's origin in the scene's frame
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> centroids;  ///< each model's centroid in its file frame
  int round = 0;
  /// True once the run's time budget is spent: a generator polls it between its steps and
  /// returns what it has (nothing half-built kept), as for an interrupt.
  std::function<bool()> over_budget;
};
/// One pose hypothesis: centred model `model` -> working-frame scene.
struct PoseHypothesis {
  int model = 0;
  Pose pose;
};
/// External hypotheses (the FPFH baseline), best first; the detector refines, verifies and
/// selects them exactly as it does the swarms' best poses (ProposeOptions::generator_mode).
using HypothesisGenerator = std::function<std::vector<PoseHypothesis>(const GeneratorInput&)>;

/// How a generator's hypotheses combine with the swarms'.
enum class GeneratorMode {
  kReplace,  ///< the generator's hypotheses only, no swarms (`--method fpfh`)
  kUnion,    ///< the swarms' best poses, then the generator's, each round (`--method both`)
};

/// Prepare scene: filters, the support plane, the sensor.
struct SceneOptions {
  double max_range = 0.0;  ///< drop points farther than this from the viewpoint (m); 0 = 1 km from
                           ///< the scene's median point
  std::optional<Bounds> crop;    ///< keep only points inside this box
  double voxel = 0.0;            ///< voxel-grid downsampling edge (m); 0 = off
  bool remove_plane = false;     ///< remove the dominant (support) plane by RANSAC
  double plane_threshold = 0.0;  ///< RANSAC inlier distance (m); 0 = from tau and the point spacing
  bool sor = false;              ///< statistical outlier removal
  /// The input's image grid when it is organized (a depth camera's width x height points,
  /// row-major, non-finite where nothing returned; 0 = unorganized): the depth-camera filters
  /// below need it. The CLI sets it from the PCD header or the BOP depth image, the Python
  /// package from its Cloud's grid (IsImageGrid).
  size_t image_width = 0, image_height = 0;
  /// The two depth-camera filters' settings when on (`evorec detect --depth-filter`).
  static constexpr double kFlyingPixelAngle = 15.0;
  static constexpr int kDepthSmoothing = 1;
  /// Drop flying pixels of an organized input (DropFlyingPixels: fewer than two image
  /// neighbours farther than this angle, degrees, from the ray through the point); 0 = off.
  /// On by default: with the smoothing, held-out depth-camera piles went from 57 % to 70 %
  /// recall and 75 % to 88 % strict precision (docs/results/detect-piles.md). They change
  /// nothing on an unorganized input.
  double flying_pixel_angle = kFlyingPixelAngle;
  /// Edge-preserving depth smoothing of an organized input (SmoothDepth): window radius in
  /// pixels (0 = off) and the same-surface range tolerance, relative to the range.
  int depth_smoothing = kDepthSmoothing;
  double depth_smoothing_tolerance = 0.01;
  std::optional<Eigen::Vector3d>
      viewpoint;           ///< sensor position; default the cloud's, else the origin
  bool free_space = true;  ///< use occlusion and free-space reasoning when the sensor is known
};

/// Whether a scan of `points` points that its file lays out as `width` x `height` (a PCD's
/// WIDTH and HEIGHT, a BOP depth image) is organized: more than one row, one point per pixel.
/// A laser scan's PCD (HEIGHT 1) is not.
inline bool IsImageGrid(size_t width, size_t height, size_t points) {
  return height > 1 && width > 0 && width * height == points;
}

/// Prepare models: the samples the stages evaluate.
struct ModelOptions {
  size_t search_points = 200;   ///< model points the swarms evaluate
  size_t verify_points = 1500;  ///< model points verification and ICP use
};

/// Propose: where the pose hypotheses come from.
struct ProposeOptions {
  optim::Params search = DefaultSearch();  ///< per-swarm optimizer parameters (seed is overridden)
  int swarms_per_seed = 3;                 ///< independent swarms per (model, seed position)
  /// grid seeds per (model, cluster) for clusters larger than the model
  int max_seeds_per_cluster = 32;
  double search_tau_factor = 2.5;  ///< the swarms' truncation is this times tau (wider basins)
  /// a model is not seeded on clusters smaller than this fraction of its diameter
  double min_cluster_fraction = 0.35;
  /// also propose each model with its principal axes along a model-sized cluster's
  bool axis_proposals = false;
  /// Run the swarms on the device loop when the backend is on a GPU (the whole search on the
  /// card, only the bests come back). Opt-in: its kernels match the host objective on PoCL and
  /// on an H200 (resident/test_resident SceneObjective*), but the detector end to end has not
  /// yet run on a GPU.
  bool device_loop = false;
  HypothesisGenerator generator;  ///< when set, replaces or adds to the swarms (generator_mode)
  GeneratorMode generator_mode = GeneratorMode::kReplace;
  std::string generator_name;  ///< reported as the method, e.g. "fpfh-gc"

  static optim::Params DefaultSearch();
};

/// Refine: ICP and the local moves tried around each proposal.
struct RefineOptions {
  bool icp = true;  ///< refine hypotheses with point-to-point ICP
  /// A hypothesis whose score with the sparse search model (verification without the clutter
  /// probe) is below this after the coarse ICP is screened out, as one with under 40 % inliers
  /// is: neither verified in full nor turned (0 = off). In piles every swarm ends on some
  /// surface, so the inlier screen almost never fires and each of ~130 hypotheses per round
  /// costs ~4 ICPs and full verifications. Off by default: 0.1 gave the same counts on the
  /// piles' odd and even seeds (73/110, 75/118) at ~0.85-0.9x the CPU, but on clutter scene 1
  /// it screened a horse (36 % visible) at sparse score 0.05 that a turn would have brought to
  /// the true pose (score 0.92) (docs/results/detect-speed.md, seventh session).
  double screen_score = 0.0;
  /// turns tried about each principal axis of a well-placed hypothesis (0 = off)
  int spin_steps = 11;
  int spin_candidates = 3;  ///< best turns (by the search objective) refined by ICP and verified
  /// a turn is a candidate when its objective is at most this worse than the pose's
  double spin_margin = 0.05;
  /// A hypothesis whose verification score is at least this gets its best
  /// `wide_spin_candidates` turns refined, whatever their search objective (a mug at its
  /// centroid with the handle turned, whose true turn the objective ranks low). Off (0) by
  /// default: with 0.6 / 11 and dedupe_refined, the piles' odd seeds gave 74 of 110 instances
  /// (73 before) and 13 false positives (15), but the held-out even seeds 76 of 118 (75) and
  /// 21 false positives (19) (docs/results/data/detect-piles_propose_*.log).
  double wide_spin_score = 0.6;
  int wide_spin_candidates = 0;
  /// Also turn about the model's near-symmetry axis (stages::NearSymmetryAxis) when it is not
  /// within 10 degrees of a principal axis: a mug's principal axes are nearly isotropic. Off by
  /// default: on the odd seeds, with the wide turns, it found no more instances than the wide
  /// turns alone (74 of 110) and accepted one more wrong pose.
  bool symmetry_turns = false;
  /// Turns refined beyond spin_candidates: those the sparse model's quick verification scores
  /// best (visible surface and free space; 0 = off). Off by default, as turn_passes: with
  /// both (3, 2) and symmetry_turns, held-out piles (even seeds 26-36) gave +1 found, +2 false
  /// positives at +24 % CPU (docs/results/detect-piles.md, tenth session).
  int seen_turn_candidates = 0;
  /// Only a hypothesis verified at least this well gets the seen turns and a next pass (in a
  /// pile most hypotheses lie on clutter).
  double seen_turn_score = 0.3;
  /// Turn searches per hypothesis: one that moved the pose to a better turn searches again
  /// from there (a three-fold statuette's first search can end at a wrong turn whose true
  /// turn, 120 degrees away, is no turn of the pose it started from).
  int turn_passes = 1;
  /// Hypotheses that ICP moved onto the pose of a better swarm's are dropped before the turns
  /// (off by default: measured only on 4 pile scans, same detections at ~15 % less CPU).
  bool dedupe_refined = false;
  int slide_steps = 6;  ///< shifts tried each way along each principal axis, up to 0.75 x the model
                        ///< radius (0 = off)
  /// fine ICP with the verification model before the thresholds (near misses)
  bool polish = false;
};

/// Verify: the evidence terms and the acceptance thresholds.
struct VerifyOptions {
  double min_score = 0.7;              ///< score threshold in [0, 1]
  double min_inlier_fraction = 0.55;   ///< inliers / expected visible points
  double min_expected_fraction = 0.2;  ///< expected (visible, unoccluded) / visible points
  size_t min_inliers = 25;             ///< absolute evidence floor
  double clutter_radius_tau = 2.5;     ///< clutter probe radius, in units of tau (0 = off)
  /// score penalty per unexplained nearby scene point, relative to explained ones
  double clutter_weight = 1.0;
  /// Unexplained nearby points / explained ones above which a hypothesis is rejected (a small
  /// box on a face or the head of a larger object). 0.12: chosen on the even scenes of
  /// detect_experiment, checked on the odd ones (docs/results/detect.md).
  double max_clutter_fraction = 0.12;
  /// Smooth-surface segments (region growing, neighbours' normals within this angle, degrees)
  /// weigh the clutter: an unexplained nearby point counts by the share of the hypothesis'
  /// explained points on its segment, so a touching neighbour's surface barely counts; 0 = off.
  /// Off by default: 30 found one more of 38 pile instances at the true poses but cost 2 false
  /// positives on the 48 clutter scenes (docs/results/detect-piles.md).
  double segment_angle = 0.0;
  /// Model points seen at more than this incidence (degrees between the normal and the ray to
  /// the sensor) are not expected: real scanners lose grazing returns, and counting them made
  /// correct poses in piles free-space violators. 85 (was 90, every facing point): on the true
  /// poses of the piles' odd seeds 90 / 85 / 80 / 75 accept 102 / 103 / 103 / 105 of 118, but
  /// 80 and below let an FPFH mallet onto a box (tests/baseline; docs/results/detect-piles.md).
  double max_incidence = 85.0;
  /// Model points seen at more than this incidence (degrees) with no return anywhere around
  /// them in the range image are not expected (VerifyContext::unobserved_cos); 90 = off.
  /// Off by default until checked on the 48 clutter scenes; with 60 (and continuation_angle
  /// 45, min_score 0.76) the true poses of the piles' odd seeds pass 107 of 110 instead of 92:
  /// the depth camera returns nothing beyond ~78 degrees, so a correct box had its steep
  /// faces' 130-160 points "missing" (inlier fraction 0.77). docs/results/data/verify-piles.md.
  double unobserved_incidence = 90.0;
  /// Clutter only where the scene continues the surface the model explains
  /// (VerifyContext::normals): normals within this angle (degrees), points within
  /// continuation_tol_tau * tau of the anchor's tangent plane; scene points seen at more than
  /// veil_incidence degrees never count; 0 = every unexplained nearby point counts. Off by
  /// default: 45 takes touching neighbours and flying pixels out of the clutter of correct pile
  /// poses (clutter 0.12-0.40 -> ~0), but lets 4 false milk cartons through on the Kinect scene
  /// (tests/detect/real_data_test.cpp; scores 0.76-0.83, clutter 0.01-0.10).
  double continuation_angle = 0.0;
  double continuation_tol_tau = 1.0;
  /// > 0: the continuation rule follows curved surfaces (detect/continuation.cpp) of at least
  /// this radius of curvature (in tau) instead of the anchor's tangent plane; 0 = the tangent
  /// plane. The tangent plane misses a horse's body or a mallet's head around a small model
  /// posed on them (issue 8's scenes 10 and 17); 3 rejects both there, but was not measured on
  /// the held-out piles, so the default is 0 (docs/results/detect-piles.md, tenth session).
  double continuation_radius_tau = 0.0;
  /// ... and each step of the path stays within this many tau of the arc through its ends:
  /// 0.25 (with 1, a box's face a few millimetres below its neighbour's joined it: issue 8's
  /// scene 5, a true box_bar at clutter 0.124).
  double continuation_step_tol_tau = 0.25;
  double veil_incidence = 75.0;
};

/// Select: conflicts between hypotheses, explain-away rounds, the instance limit.
struct SelectOptions {
  /// shared scene points / the smaller set above which two hypotheses conflict
  double max_overlap = 0.3;
  int max_instances = 0;  ///< 0 = no limit
  int max_rounds = 2;     ///< explain-away rounds
};

/// Compete: after the explain-away rounds, each accepted detection's region is proposed again
/// with every model (its own too, at other starts), refined and verified like any round's
/// hypotheses, and the final selection chooses among them by what they explain. A small box
/// accepted on part of a missed larger object, or a statuette at a wrong turn, has nothing to
/// compete with otherwise: its points are taken, so later rounds propose around them.
struct CompeteOptions {
  bool enabled = false;
  /// swarms per (accepted detection, model), seeded where the model's centroid can be if the
  /// detection's points lie on it (0 = no swarms; none either with GeneratorMode::kReplace)
  int swarms = 2;
  /// The generator (when set) proposes too, on the scene points within the detection's radius
  /// plus `generator_reach` largest-model radii of its centre. Off by default: on three odd
  /// pile scans the FPFH generator there changed no count and cost ~5x the swarms (reach 2).
  bool generator = false;
  double generator_reach = 2.0;
};

struct DetectOptions {
  SceneOptions scene;
  ModelOptions models;
  ProposeOptions propose;
  RefineOptions refine;
  VerifyOptions verify;
  SelectOptions select;
  CompeteOptions compete;
  double tau = 0.0;  ///< robust truncation (m); 0 = 5 % of the median model diameter, >= 2.5 x the
                     ///< scene spacing
  double time_budget_ms = 0.0;  ///< 0 = none
  uint64_t seed = 1;
  /// fill DetectResult::rejected with every refined hypothesis (diagnostics)
  bool keep_rejected = false;
  /// CPU threads for the per-hypothesis refinement (ICP, verification, turns); 0 = all cores.
  /// The detections do not depend on it: each hypothesis is refined on its own and the
  /// results are merged in a fixed order (the selection and explain-away stay sequential).
  int threads = 0;
};

/// Checks option values; throws Error(kUsage) naming the option and value.
void ValidateOptions(const DetectOptions& options);

}  // namespace evorec::detect
