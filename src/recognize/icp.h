// Point-to-point ICP that descends the paper's target-centric fitness: every target point is
// paired with its nearest posed reference point, so each step lowers F(T, M(R)) exactly.
#pragma once
#include <vector>

#include "core/cloud.h"
#include "core/nearest.h"
#include "core/pose.h"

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

}  // namespace evorec::recognize
