// Point-to-point ICP that descends the paper's target-centric fitness: every target point is
// paired with its nearest posed reference point, so each step lowers F(T, M(R)) exactly.
#pragma once
#include <vector>

#include "core/cloud.h"
#include "core/nearest.h"
#include "core/pose.h"
#include "recognize/closest_grid.h"

namespace evorec::recognize {

struct IcpOptions {
  int max_iterations = 30;
  double min_improvement = 1e-4;  ///< relative fitness gain below which iteration stops
  /// Pairs farther than this (m) are ignored (0 = keep all, the exact fitness).
  double max_correspondence = 0.0;
};

struct IcpResult {
  Pose pose;           ///< reference -> target
  double fitness = 0;  ///< mean squared nearest distance of target points at `pose`
  int iterations = 0;
};

/// Mean over target points of the squared distance to the nearest point of `pose`(reference);
/// `reference_index` indexes the reference in its own frame.
double TargetCentricFitness(const NearestIndex& reference_index, const std::vector<Point>& target,
                            const Pose& pose);

/// The fraction of target points within `tau` of the posed reference.
double InlierFraction(const NearestIndex& reference_index, const std::vector<Point>& target,
                      const Pose& pose, double tau);

/// Refines `initial` (reference -> target).
IcpResult RefineIcp(const NearestIndex& reference_index, const std::vector<Point>& reference,
                    const std::vector<Point>& target, const Pose& initial,
                    const IcpOptions& options = {});

/// Principal axes of `points` about their centroid: unit columns, largest variance first.
Eigen::Matrix3d PrincipalAxes(const std::vector<Point>& points);

/// `pose` turned about the reference's principal axes (`axes`, in the reference frame, through
/// `pivot`, a reference-frame point that stays put) by every multiple of `step_deg` below 360:
/// 3 * (360 / step - 1) poses, the half turns (flips) included. ICP from a pose that fits a
/// revolution body but misplaces a handle or spout cannot leave that basin; one of these can.
std::vector<Pose> RotatedStarts(const Pose& pose, const Eigen::Matrix3d& axes,
                                const Eigen::Vector3d& pivot, double step_deg);

/// ICP whose pairs come from `grid` (approximate nearest points, one lookup each). The fitness
/// it returns is over those pairs: an upper bound of the exact one, for ranking starts.
IcpResult GridIcp(const ClosestPointGrid& grid, const std::vector<Point>& reference,
                  const std::vector<Point>& target, const Pose& initial, const IcpOptions& options = {});

struct MultiStartOptions {
  IcpOptions coarse{20, 1e-3, 0.0};  ///< the short ICP run from every start (on the grid)
  size_t coarse_points = 500;        ///< target subsample of the coarse runs
  int polish = 3;                    ///< distinct best coarse results refined by `fine`
  IcpOptions fine;                   ///< grid ICP on the whole target (then the exact ICP)
  /// Finish the best polished result with the exact ICP and return its exact fitness; false
  /// returns the grid ICP's pose and fitness (the caller refines the few that matter).
  bool exact = true;
};

/// ICP from every start on a subsample of `target` (grid pairs; exact pairs when `grid` is
/// empty), then ICP on the whole target from the `polish` best distinct coarse results; returns
/// the best (with `exact`, after the exact ICP, with its exact fitness over all of `target`).
/// Deterministic: the same starts give the same answer.
IcpResult MultiStartIcp(const NearestIndex& reference_index, const ClosestPointGrid& grid,
                        const std::vector<Point>& reference, const std::vector<Point>& target,
                        const std::vector<Pose>& starts, const MultiStartOptions& options = {});

}  // namespace evorec::recognize
