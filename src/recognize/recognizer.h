// The paper's single-object recognizer: one optimization per reference model, all advanced in
// lockstep over one batched backend, ranked by the best target-centric fitness.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "core/deadline.h"
#include "core/pose.h"
#include "fitness/backend.h"
#include "geometry/closest_grid.h"
#include "geometry/icp.h"
#include "geometry/neighbours.h"
#include "io/model_db.h"
#include "optim/optimizer.h"

namespace evorec::search {
class PoseSearch;
struct SearchRequest;
struct SearchResult;
}  // namespace evorec::search

namespace evorec::recognize {

using geometry::IcpResult;

struct RecognizerOptions {
  optim::Params search = optim::Params::Defaults(optim::Method::kPsoGlobal);
  int swarms = 1;                   ///< independent swarms (restarts run in parallel) per reference
  double translation_range = 0.1;   ///< ± box around the target centroid (m), the paper's 10 cm
  size_t max_target_points = 4000;  ///< deterministic subsample above this (ranking and ICP)
  /// Target points the search evaluates (0 = max_target_points). Fewer points make each
  /// generation cheaper, so the same time buys more swarms; the exact re-ranking and ICP then
  /// use max_target_points.
  size_t search_target_points = 1000;
  size_t max_reference_points = 4000;
  /// Target points farther than this (m) from the target's per-axis median are dropped as
  /// outliers with a warning; 0 = 10 x the largest model diameter, at least 1 m.
  double max_range = 0.0;
  bool refine = true;         ///< ICP on the exact fitness after the search
  int refine_candidates = 3;  ///< top references (by exact fitness) refined before ranking
  /// Multi-start refinement (with `refine`) before the ICP: for every reference, ICP from each
  /// swarm's best pose and from the best one turned about the reference's principal axes by
  /// every multiple of this angle (degrees; 0 = off), short runs on grid pairs over a target
  /// subsample, then grid ICP on the whole target from the best three; the references are then
  /// ranked by exact fitness and the `refine_candidates` best get the exact ICP.
  double multistart_step_deg = 30.0;
  /// View check (with `refine`): among the poses within this relative margin of the best exact
  /// fitness (every distinct multi-start result of the `refine_candidates` best references),
  /// the one whose posed reference leaves the least of its surface unexplained where the view
  /// shows the object wins (UnexplainedFraction); 0 = off, the lowest fitness wins.
  double view_margin = 0.2;
  /// Distinct multi-start results per reference kept as alternatives for the view check: this
  /// many of the lowest fitness, and 3 more that explain the view best among the near-best.
  int view_alternatives = 4;
  /// Covering starts (with `refine` and the multi-start): this many rotations spread over
  /// SO(3), each placed to cover the target (CoveringStarts), screened by short grid ICP on a
  /// small target subsample; the `covering_keep` best join the multi-start. For a partial view
  /// the search's best pose can be far from the truth in every reference. 0 = off.
  int covering_rotations = 128;
  int covering_keep = 16;
  /// A pose other than the lowest-fitness one wins only when it leaves at least this fraction
  /// of the reference's points less unexplained.
  double view_min_gain = 0.02;
  /// With the view check: other poses of the winner within this relative fitness margin of it
  /// and within view_min_gain of its unexplained fraction, yet distinct from it, are reported
  /// in RecognizeResult::ambiguous (the view cannot tell them apart); 0 = off.
  double ambiguity_margin = 0.1;
  /// Run the whole search on the device (src/resident) when the backend is cuda or opencl with
  /// the field strategy and the search has no polish or time budget; else the host loop.
  bool device_loop = false;
  /// Where the multi-start's grid ICP runs: kAuto on the host's threads for now (the GPU once
  /// the CUDA batches are checked on a card); kBackend on the backend's device whatever it is (an OpenCL CPU
  /// device too); kHost on the host. The device computes in float (Backend::RunGridIcp).
  enum class RefineOn { kAuto, kHost, kBackend };
  RefineOn refine_on = RefineOn::kAuto;
  /// CPU threads for the per-reference refinement, re-ranking and scoring (0 = all cores);
  /// the result does not depend on it.
  int threads = 0;
  /// The run's deadline (the CLI starts it after loading); when none, one of
  /// search.time_budget_ms starts with each Recognize call. Every stage polls it.
  Deadline deadline;
};

/// One reference's best alignment; `pose` maps model-file coordinates to target coordinates.
struct Candidate {
  std::string model;
  int model_index = 0;
  Pose pose;
  double fitness = 0;          ///< mean squared nearest distance (m^2), lower is better
  double rmse = 0;             ///< sqrt(fitness)
  double inlier_fraction = 0;  ///< target points within 0.025 * diameter of the posed model
  double score = 0;            ///< in [0,1], higher is better: the inlier fraction
  bool refined = false;
  /// UnexplainedFraction of the pose when the view check compared it, else -1.
  double unexplained = -1;
};

/// A pose of the winning reference that explains the view as well as the returned one.
struct AlternativePose {
  Pose pose;  ///< model-file coordinates to target coordinates, like Candidate::pose
  double fitness = 0;
  double unexplained = 0;
};

struct TimingMs {
  double prepare = 0, search = 0, refine = 0;
};

struct RecognizeResult {
  std::vector<Candidate> candidates;  ///< every reference, best first
  optim::Status status = optim::Status::kOk;
  int generations = 0;
  uint64_t evaluations = 0;
  bool device_loop = false;  ///< the search ran on the device (RecognizerOptions::device_loop)
  TimingMs timing;
  DropCounts dropped;
  std::vector<std::string> warnings;
  /// Poses of candidates[0]'s model that the view cannot tell from candidates[0].pose (fitness
  /// within ambiguity_margin, unexplained within view_min_gain) although they differ by more
  /// than 5 degrees or 5 mm (ADD-S over 10 % of the diameter for a symmetric model), best
  /// first; empty when the view decides the pose.
  std::vector<AlternativePose> ambiguous;
  double margin() const {  ///< runner-up fitness minus winner fitness (m^2)
    return candidates.size() < 2 ? 0.0 : candidates[1].fitness - candidates[0].fitness;
  }
};

class Recognizer {
 public:
  /// Uploads every model of `db` to `backend` (centred in double precision), and to the device
  /// loop's engine with `device_loop`.
  Recognizer(const io::ModelDatabase& db, fitness::Backend& backend, RecognizerOptions options);
  ~Recognizer();
  /// Throws Error(kDataErr) for a target with fewer than 3 finite points.
  RecognizeResult Recognize(const Cloud& target, const optim::Progress& progress = {});
  /// The search's seed for the next Recognize calls (a database loaded once, many seeded runs).
  void SetSeed(uint64_t seed) { options_.search.seed = seed; }
  /// Whether the search runs on the device (RecognizerOptions::device_loop, where it can).
  bool device_loop() const;
  /// Throughput on the device: searches these targets ahead, all in one batch (every generation
  /// of every search in one launch: PoseSearch::RunBatch), and a later Recognize of one of them
  /// takes its search from the batch, the same search it would run itself. Replaces the
  /// previous batch; targets that fail to prepare are left out (their Recognize fails as it
  /// would). Does nothing on the host loop, where a batch gains nothing and each target keeps
  /// its own time budget.
  void SearchAhead(const std::vector<const Cloud*>& targets);

 private:
  struct Reference {
    std::vector<Point> points;  ///< centred at the model centroid
    Eigen::Vector3d centroid;
    double diameter = 0;
    Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< principal axes of `points`
    std::vector<Point> view_points;  ///< <= 1000 of `points`, scored by the view check
    std::shared_ptr<const geometry::KdTree> index;  ///< over `points`, for exact fitness and ICP
    std::shared_ptr<const geometry::ClosestPointGrid>
        grid;  ///< approximate pairs for the multi-start ICP (lazy)
  };
  /// A pose of one reference that the view check weighs.
  struct Hypothesis {
    int ref = 0;
    Pose pose;
    double fitness = 0;
    double unexplained = 0;
    bool refined = false;  ///< after the exact ICP
  };
  /// The target as the stages see it, and what preparing it reported.
  struct Prepared {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< caller's frame
    Cloud centred;  ///< finite, near, centred, <= max_target_points
    Cloud search;   ///< <= search_target_points of `centred`
    DropCounts dropped;
    std::vector<std::string> warnings;
  };
  Prepared Prepare(const Cloud& input) const;
  /// The search (`ahead`: SearchAhead's, taken as it is), or (the budget gone before its first
  /// generation) a result with status timeout and no swarms; cands and centred_pose then hold
  /// the unrotated centroid-on-centroid guess.
  search::SearchResult Search(const Cloud& search_target, search::SearchResult* ahead,
                              const optim::Progress& progress, std::vector<Candidate>& cands,
                              std::vector<Pose>& centred_pose);
  /// One box per (reference, swarm), box-major.
  search::SearchRequest Request() const;
  /// SearchAhead's entry for a target of the same points and origin as `input`: its prepared
  /// target and search, taken out of ahead_.
  bool TakeAhead(const Cloud& input, Prepared& prepared, search::SearchResult& found);
  void RankExact(const Cloud& scored, const std::vector<Pose>& centred_pose,
                 std::vector<Candidate>& cands);
  void Finish(const Prepared& p, const Cloud& scored, const std::vector<Pose>& centred_pose,
              int view_winner, std::vector<Candidate>& cands);
  std::vector<IcpResult> RunIcps(const std::vector<Point>& target,
                                 const std::vector<fitness::IcpStart>& starts,
                                 const geometry::IcpOptions& options);
  // `seen` indexes `centred` (null without the view check).
  std::vector<std::vector<IcpResult>> MultiStart(const Cloud& centred,
                                                 const geometry::NeighbourSearch* seen,
                                                 const optim::RunResult& run,
                                                 const std::vector<Candidate>& cands,
                                                 std::vector<Pose>& centred_pose);
  int RefineBest(const Cloud& centred, const geometry::NeighbourSearch* seen,
                 const std::vector<std::vector<IcpResult>>& alternatives,
                 std::vector<Pose>& centred_pose, std::vector<Candidate>& cands,
                 std::vector<Hypothesis>& ambiguous);
  int ViewCheck(const Cloud& centred, const geometry::NeighbourSearch& seen, double best_f,
                std::vector<Hypothesis>& close, std::vector<Pose>& centred_pose,
                std::vector<Candidate>& cands);
  std::vector<Hypothesis> Ambiguous(int winner, const std::vector<Hypothesis>& close,
                                    const std::vector<Pose>& centred_pose,
                                    const std::vector<Candidate>& cands) const;

  const io::ModelDatabase& db_;
  fitness::Backend& backend_;
  RecognizerOptions options_;
  double max_range_ = 0.0;          ///< options_.max_range, or its default from the models
  bool refine_on_backend_ = false;  ///< RefineOn resolved
  std::vector<Reference> references_;
  Deadline deadline_;                           ///< of the current Recognize call
  std::vector<Eigen::Matrix3d> covering_;       ///< SpreadRotations(options_.covering_rotations)
  std::unique_ptr<search::PoseSearch> search_;  ///< host or device loop (device_loop)
  struct Ahead;                                 ///< a search of SearchAhead's, not taken yet
  std::vector<Ahead> ahead_;
};

/// The distance within which the view check (UnexplainedFraction) counts a posed reference
/// point as seen: 2.5 % of the model's diameter, or twice the fit's rmse where that is larger.
double ViewTolerance(double diameter, double fitness);

/// Deterministic subsample of at most `max_points` points (a fixed stride walk).
std::vector<Point> Subsample(const std::vector<Point>& points, size_t max_points);

}  // namespace evorec::recognize
