// The recognizer's refinement on the geometry layer's ICP, which descends the paper's
// target-centric fitness (every target point paired with its nearest posed reference point):
// starts from the search, from turns about the principal axes and from covering poses, screened
// and polished on closest-point-grid pairs, finished on exact ones.
#pragma once
#include <functional>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"
#include "geometry/closest_grid.h"
#include "geometry/icp.h"
#include "geometry/neighbours.h"

namespace evorec::recognize {

using geometry::ClosestPointGrid;
using geometry::IcpOptions;
using geometry::IcpResult;
using geometry::NeighbourSearch;

/// Target-centric point-to-point ICP options: `iterations` steps at most, stopping when the
/// fitness falls by less than `min_improvement` of it.
IcpOptions TargetCentricIcp(int iterations = 30, double min_improvement = 1e-4);

/// Mean over target points of the squared distance to the nearest point of `pose`(reference);
/// `reference_index` indexes the reference in its own frame.
double TargetCentricFitness(const NeighbourSearch& reference_index,
                            const std::vector<Point>& target, const Pose& pose);

/// The fraction of target points within `tau` of the posed reference.
double InlierFraction(const NeighbourSearch& reference_index, const std::vector<Point>& target,
                      const Pose& pose, double tau);

/// Refines `initial` (reference -> target) on exact pairs (geometry::Icp, target to model).
IcpResult RefineIcp(const NeighbourSearch& reference_index, const std::vector<Point>& reference,
                    const std::vector<Point>& target, const Pose& initial,
                    const IcpOptions& options = TargetCentricIcp());

/// `pose` turned about the reference's principal axes (`axes`, in the reference frame, through
/// `pivot`, a reference-frame point that stays put) by every multiple of `step_deg` below 360:
/// 3 * (360 / step - 1) poses, the half turns (flips) included. ICP from a pose that fits a
/// revolution body but misplaces a handle or spout cannot leave that basin; one of these can.
std::vector<Pose> RotatedStarts(const Pose& pose, const Eigen::Matrix3d& axes,
                                const Eigen::Vector3d& pivot, double step_deg);

/// ICP whose pairs come from `grid` (approximate nearest points, one lookup each). The fitness
/// it returns is over those pairs: an upper bound of the exact one, for ranking starts.
IcpResult GridIcp(const ClosestPointGrid& grid, const std::vector<Point>& reference,
                  const std::vector<Point>& target, const Pose& initial,
                  const IcpOptions& options = TargetCentricIcp());

/// `n` rotations spread evenly over SO(3) (a Halton sequence through Shoemake's uniform
/// quaternions), the identity first; deterministic.
std::vector<Eigen::Matrix3d> SpreadRotations(int n);

/// Starts that need no estimate of the pose: every rotation of `rotations`, translated so that
/// the posed reference covers the target. Its centroid goes on the target's centroid; and where
/// the posed reference outreaches the target along an axis by more than 10 % (the paper's
/// occlusion cuts everything beyond a plane normal to an axis), also the reference's slab of the
/// target's extent at either end of that axis goes on the target's centroid.
std::vector<Pose> CoveringStarts(const std::vector<Point>& reference,
                                 const std::vector<Point>& target,
                                 const std::vector<Eigen::Matrix3d>& rotations);

/// The `keep` best distinct results (by grid fitness) of short grid ICP runs from `starts` on
/// `target` (subsample it first): a cheap screen of many starts.
std::vector<Pose> ScreenStarts(const ClosestPointGrid& grid, const std::vector<Point>& reference,
                               const std::vector<Point>& target, const std::vector<Pose>& starts,
                               int keep, const IcpOptions& options = TargetCentricIcp(10, 1e-3));

struct MultiStartOptions {
  IcpOptions coarse = TargetCentricIcp(20, 1e-3);  ///< the short run from every start (grid)
  size_t coarse_points = 500;                      ///< target subsample of the coarse runs
  int polish = 3;                        ///< distinct best coarse results refined by `fine`
  IcpOptions fine = TargetCentricIcp();  ///< grid ICP on the whole target (then the exact ICP)
  /// Finish the best polished result with the exact ICP and return its exact fitness; false
  /// returns the grid ICP's pose and fitness (the caller refines the few that matter).
  bool exact = true;
  /// Optional view score of a pose (lower is better, e.g. UnexplainedFraction): then also the
  /// `view_polish` distinct coarse results with the lowest score among those within
  /// `view_margin` (relative) of the best coarse fitness are polished, so a pose that explains a
  /// partial view is not crowded out by poses of a slightly lower fitness.
  std::function<double(const Pose&)> view;
  int view_polish = 3;
  double view_margin = 0.3;
};

/// ICP from every start on a subsample of `target` (grid pairs; exact pairs when `grid` is
/// empty), then ICP on the whole target from the `polish` best distinct coarse results; returns
/// the best (with `exact`, after the exact ICP, with its exact fitness over all of `target`).
/// Deterministic: the same starts give the same answer.
IcpResult MultiStartIcp(const NeighbourSearch& reference_index, const ClosestPointGrid& grid,
                        const std::vector<Point>& reference, const std::vector<Point>& target,
                        const std::vector<Pose>& starts, const MultiStartOptions& options = {});

/// The same runs, but every polished result (at most `options.polish` distinct poses, best
/// first by their fitness; with `exact`, each finished by the exact ICP): the alternatives a
/// partial view cannot tell apart by the target-centric fitness alone.
std::vector<IcpResult> MultiStartIcpAll(const NeighbourSearch& reference_index,
                                        const ClosestPointGrid& grid,
                                        const std::vector<Point>& reference,
                                        const std::vector<Point>& target,
                                        const std::vector<Pose>& starts,
                                        const MultiStartOptions& options = {});

// The halves of the multi-start, for a caller that batches each stage over many references
// (the recognizer's device refinement): MultiStartIcpAll is these in order.
/// `target` thinned to `points` by a fractional stride (all of it for 0 or fewer points).
std::vector<Point> CoarseTarget(const std::vector<Point>& target, size_t points);
/// The `keep` best distinct poses of `runs` (by fitness): ScreenStarts' choice.
std::vector<Pose> BestDistinct(const std::vector<IcpResult>& runs, int keep);
/// The coarse results to polish: the `polish` best distinct ones, and with a view score the
/// `view_polish` best explaining ones near the best fitness.
std::vector<Pose> PickPolished(const std::vector<IcpResult>& coarse_runs,
                               const MultiStartOptions& options);
/// Best (lowest fitness) first, ties in their order.
void SortByFitness(std::vector<IcpResult>& results);

/// What a partial view says against a pose: the fraction of the posed reference's points
/// (`reference`, posed by `pose` into the target's frame) that no target point lies within
/// `tau` of (`target_index` indexes the target), although they lie where the view shows the
/// object. Without a sensor the view is the paper's occlusion, everything beyond a plane normal
/// to one axis cut away: each of the six cuts (beyond the target's extent minus `tau` along ±x,
/// ±y, ±z) and no cut are tried and the one that excuses the most missing points counts.
/// 0 = the view is fully explained; the truth scores near 0 under such a cut.
double UnexplainedFraction(const NeighbourSearch& target_index, const std::vector<Point>& target,
                           const std::vector<Point>& reference, const Pose& pose, double tau);

}  // namespace evorec::recognize
