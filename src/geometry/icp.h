// One ICP for every caller: point-to-point (closed form, Umeyama without scale) or
// point-to-plane (linearised, 6x6 normal equations); pairs found in either direction, exactly
// (a NeighbourSearch) or approximately (a ClosestPointGrid); optional visibility and a
// shrinking correspondence radius. Poses map model coordinates to target coordinates.
#pragma once
#include <optional>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"
#include "geometry/closest_grid.h"
#include "geometry/neighbours.h"

namespace evorec::geometry {

enum class IcpMetric {
  kPointToPoint,
  kPointToPlane,  ///< needs the normals of the searched cloud
};

/// Which cloud's points look for partners; the other cloud is the searched one.
enum class Pairing {
  /// Every target point with its nearest posed model point: with exact unbounded pairs the
  /// fitness is the target-centric one, F(T, M(R)), and each kept step lowers it. The search
  /// indexes the model in its own frame.
  kTargetToModel,
  /// Every (visible) model point with its nearest target point; the search indexes the target.
  kModelToTarget,
};

struct IcpOptions {
  IcpMetric metric = IcpMetric::kPointToPoint;
  Pairing pairing = Pairing::kTargetToModel;
  int max_iterations = 30;  ///< steps tried
  /// true: a step is kept only when it lowers the fitness (the mean squared pair distance), and
  /// the run stops when the fitness falls by less than `min_improvement` of its value. false:
  /// every step is taken and the run stops on `min_step` (a shrinking radius makes fitnesses of
  /// different iterations incomparable).
  bool monotone = true;
  double min_improvement = 1e-4;
  /// (not monotone) Stop, once past half of the iterations, when a step moves the paired model
  /// points less than this (m; the largest displacement over their bounding sphere).
  double min_step = 0.0;
  /// Pairs farther apart than the radius (m) are ignored: `radius_start` at the first iteration,
  /// shrinking linearly to `radius_end` by the last; 0 and 0 = unbounded.
  double radius_start = 0.0;
  double radius_end = 0.0;
  size_t min_pairs = 3;  ///< fewer pairs end the run (the pose stays)
  /// Visibility (kModelToTarget, with model normals): only model points whose posed normal
  /// faces this viewpoint (target frame) look for partners.
  std::optional<Eigen::Vector3d> viewpoint;
  /// Approximate pairs from this grid (over the searched cloud, in its frame; one lookup each,
  /// no radius) instead of IcpInput::search. The fitness is then over those pairs: an upper
  /// bound of the exact one, for ranking starts.
  const ClosestPointGrid* grid = nullptr;
};

/// The clouds and the exact search over the searched one (model for kTargetToModel, target for
/// kModelToTarget). Normals are needed for point-to-plane (the searched cloud's) and
/// visibility (the model's).
struct IcpInput {
  const std::vector<Point>& model;
  const std::vector<Point>& target;
  const NeighbourSearch* search = nullptr;
  const std::vector<Point>* model_normals = nullptr;
  const std::vector<Point>* target_normals = nullptr;
};

struct IcpResult {
  Pose pose;           ///< model -> target
  double fitness = 0;  ///< mean squared pair distance at `pose` (monotone; else at the
                       ///< pose before the last step); infinite when no pair was found
  int iterations = 0;  ///< steps taken
  size_t pairs = 0;    ///< pairs behind `fitness`
};

/// The rigid motion that best maps the columns of `src` onto those of `dst` (least squares, no
/// scale; Umeyama 1991 / Kabsch, as Eigen::umeyama(src, dst, false) to rounding); identity for
/// no pairs.
Pose RigidFit(const Eigen::Ref<const Eigen::Matrix3Xd>& src,
              const Eigen::Ref<const Eigen::Matrix3Xd>& dst);

/// Refines `initial`. Deterministic. Returns `initial` (with its fitness) when either cloud has
/// fewer than 3 points or fewer than options.min_pairs pairs are found.
IcpResult Icp(const IcpInput& input, const Pose& initial, const IcpOptions& options = {});

}  // namespace evorec::geometry
