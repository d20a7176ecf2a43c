// The detector's stages and what they pass each other (internal to src/detect):
//   PrepareScene  -> filters the input, centres it, removes the support plane, indexes it
//   PrepareModels -> centres and samples every model, uploads the search sample
//   per explain-away round:
//     Propose -> pose hypotheses, best first (swarms, principal axes, or the generator)
//     Refine  -> ICP, the sparse screen, turns and shifts judged by verification
//     Verify  -> the evidence (verify.h) and the acceptance thresholds (Passes)
//     Select  -> cross-model conflicts, the final ICP and explain-away
//   Compete -> each accepted detection's region proposed again with every model (opt-in)
//   FinalSelect -> the best non-conflicting set over every round.
#pragma once
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/deadline.h"
#include "detect/detector.h"
#include "detect/grid_index.h"
#include "detect/range_image.h"
#include "detect/verify.h"
#include "fitness/backend.h"
#include "geometry/neighbours.h"
#include "optim/optimizer.h"

namespace evorec::search {
class PoseSearch;
}

namespace evorec::detect::stages {

using Clock = std::chrono::steady_clock;
double CpuMs();  ///< CPU time of the whole process (every thread), milliseconds

/// A model prepared for the search: clouds centred on the model's centroid (double precision).
struct Slot {
  int model = 0;
  int reference = 0;
  Cloud search, verify, full;
  Eigen::Vector3d centroid;
  double radius = 0, diameter = 0;
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< principal axes (columns), model frame
  /// the refine stage's turn axes: the principal axes, and the near-symmetry axis when distinct
  std::vector<Eigen::Vector3d> turn_axes;
};

/// A hypothesis in the working frame: centred model -> centred scene.
struct Hypothesis {
  int slot = 0;
  int round = 0;
  Pose pose;
  Evidence evidence;
  bool passes = false;
  std::string why;  ///< rejection reason (Detection::rejected)
};

/// The scene as the stages see it: centred on its centroid (scenes at 1e6 m stay exact in
/// float), without its support plane, indexed. Not copyable: the contexts point into it.
struct WorkingScene {
  WorkingScene() = default;
  WorkingScene(const WorkingScene&) = delete;
  WorkingScene& operator=(const WorkingScene&) = delete;

  Eigen::Vector3d offset = Eigen::Vector3d::Zero();     ///< working origin, caller's frame
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();  ///< sensor, working frame
  double spacing = 0, tau = 0, search_tau = 0, cluster_tolerance = 0;
  Cloud objects;                ///< the points hypotheses must explain
  std::vector<int> full_index;  ///< objects -> DetectResult::scene
  std::optional<RangeImage> range;
  std::optional<GridIndex> grid;  ///< over objects, cells of tau (verification, explain-away)
  std::optional<geometry::GridSearch> nearest;  ///< over objects, cells of tau (ICP)
  std::vector<int> labels;                      ///< connected component of each object point
  /// the components (EuclideanClusters at cluster_tolerance, largest first): round 0's clusters
  std::vector<std::vector<int>> components;
  std::vector<int> segments;   ///< smooth-surface segment of each object point (or empty)
  std::vector<Point> normals;  ///< of each object point, towards the sensor (or empty)
  std::vector<Point> support;  ///< the removed support plane's points (or empty)
  std::optional<GridIndex> support_grid;                      ///< over support, cells of tau
  Eigen::Vector3d support_normal = Eigen::Vector3d::UnitZ();  ///< the plane's, towards the sensor
  double support_d = 0.0;                   ///< the plane: support_normal . p + support_d = 0
  VerifyContext ctx, quick_ctx;             ///< full verification; without the clutter probe
  std::atomic<int64_t> verify_ns{0};        ///< CPU time in Verify (DetectTiming::verify_cpu)
  fitness::ReferenceCentricOptions search;  ///< the swarms' (and turns') fitness
};

/// What one explain-away round works on.
struct Round {
  int index = 0;
  Cloud rest;  ///< object points no accepted detection explains yet
  std::vector<std::vector<int>> clusters;
  Clock::time_point started;  ///< the round's search began (SetTarget included)
  double left_ms = 0.0;       ///< of the time budget when it began (0 = no budget)
};

struct Proposal {
  int slot = 0;
  Pose pose;
};

/// Shared by the stages of one Detect call.
struct Run {
  const DetectOptions& o;
  fitness::Backend& backend;
  DetectResult& res;
  Clock::time_point t0;
  const DetectProgress& progress;
  std::shared_ptr<search::PoseSearch> swarm_search;  ///< made by SwarmSearch (swarm_search.h)
  bool OverBudget() const { return o.time_budget_ms > 0 && MsSince(t0) > o.time_budget_ms; }
};

/// Non-finite points, range, crop, voxel, outliers: res.scene. The viewpoint in the caller's
/// frame is returned; false when too few points remain (a warning says so).
bool FilterScene(const Cloud& input, const SceneOptions& o, DetectResult& res, Eigen::Vector3d* vp);
/// The working scene of res.scene: frame, tau (from the models' diameters), range image,
/// support plane, index, components, verification contexts.
void PrepareScene(const Eigen::Vector3d& vp, const std::vector<double>& diameters, Run& run,
                  WorkingScene& ws);

/// Every model's diameter (the database's, else computed).
std::vector<double> ModelDiameters(const io::ModelDatabase& db);
/// The axis (unit, model frame) about which the centred `sample` most nearly maps onto itself
/// under turns of 60, 120 and 180 degrees (a mug's or a burner's body).
Eigen::Vector3d NearSymmetryAxis(const Cloud& sample, double diameter);
std::vector<Slot> PrepareModels(const io::ModelDatabase& db, const std::vector<double>& diameters,
                                const DetectOptions& o, fitness::Backend& backend);

/// The round's proposals, best first, into `out`; false when the detection ends here
/// (interrupted, nothing to seed, or the generator proposed nothing).
bool Propose(const Round& round, const std::vector<Slot>& slots, const WorkingScene& ws, Run& run,
             std::vector<Proposal>& out);

/// The swarms' search over `boxes` (box_slot: the model of each), their best poses best first
/// into `out`; false when there is nothing to search or the search was interrupted.
bool RunSwarms(const Round& round, const std::vector<Slot>& slots, const WorkingScene& ws, Run& run,
               const std::vector<optim::Box>& boxes, const std::vector<int>& box_slot,
               std::vector<Proposal>& out);
/// A swarm box (any rotation) whose translations are where the centroid of an instance of
/// `slot` can lie when points spanning `b` lie on it.
optim::Box CentroidBox(const Bounds& b, const Slot& slot);
/// The generator's hypotheses for the scene points `rest`, appended to `out`; false when it
/// was interrupted.
bool RegionGeneratorProposals(const Round& round, const std::vector<Point>& rest,
                              const std::vector<Slot>& slots, const WorkingScene& ws, Run& run,
                              std::vector<Proposal>& out);

/// Refined hypotheses of the round in the proposals' order, repeats skipped, the screened ones
/// into `screened` (with keep_rejected also every verified turn that lost, why "turn"); the
/// thresholds are not applied yet.
std::vector<Hypothesis> Refine(const Round& round, const std::vector<Proposal>& proposals,
                               const std::vector<Slot>& slots, const WorkingScene& ws, Run& run,
                               std::vector<Hypothesis>& screened);

/// Pose comparison for repeats: within 0.1 model radius and 10 degrees.
bool SamePose(const Pose& a, const Pose& b, double radius);

/// An ICP run: the pair radius shrinks linearly from `start` to `end` over `iterations`.
struct IcpSchedule {
  double start = 0, end = 0;
  int iterations = 0;
};
/// Point-to-point ICP of `model`'s points facing `viewpoint` onto `target` (geometry::Icp,
/// model-to-target pairs, every step taken, at least 6 pairs).
Pose FitIcp(const Cloud& model, const Pose& init, const std::vector<Point>& target,
            const geometry::NeighbourSearch& search, const IcpSchedule& schedule,
            const Eigen::Vector3d& viewpoint);

/// The thresholds of VerifyOptions: sets h.passes (and h.why = "thresholds" when it fails).
void Judge(Hypothesis& h, const VerifyOptions& o);

/// Accepts the round's passing hypotheses that conflict with none accepted so far (best
/// explaining first), fits them finely and marks what they explain in `taken`; returns how
/// many it accepted. Losers go to `rejected`, winners to `accepted` and `pool`.
size_t SelectRound(int round, std::vector<Hypothesis> round_h, const std::vector<Slot>& slots,
                   const WorkingScene& ws, const DetectOptions& o, std::vector<bool>& taken,
                   std::vector<Hypothesis>& accepted, std::vector<Hypothesis>& rejected,
                   std::vector<Hypothesis>& pool);
/// The final fit of an accepted hypothesis: ICP with the verification model at a tighter
/// radius, kept when it scores at least as well.
void FineFit(Hypothesis& h, const Slot& slot, const WorkingScene& ws);
/// Compete: every hypothesis of `winners` (the rounds' final selection) has its region proposed
/// again with every model (CompeteOptions); the passing hypotheses join `pool`, the others
/// `rejected`. Returns how many joined.
size_t Compete(const std::vector<Hypothesis>& winners, const std::vector<Slot>& slots,
               const WorkingScene& ws, Run& run, std::vector<Hypothesis>& pool,
               std::vector<Hypothesis>& rejected);
/// The final selection over every round's passing hypotheses: accepted ones, the others
/// (accepted in their round, lost here) into `lost`.
std::vector<Hypothesis> FinalSelect(std::vector<Hypothesis> pool, const SelectOptions& o,
                                    std::vector<Hypothesis>& lost);
/// The hypothesis as a Detection in the caller's frame.
Detection ToDetection(const Hypothesis& h, const std::vector<Slot>& slots,
                      const io::ModelDatabase& db, const WorkingScene& ws);

}  // namespace evorec::detect::stages
