// Surface normals for clouds that come without them: PCA over the k nearest distinct
// neighbours, oriented towards a viewpoint (a sensor) or away from a point (a model's centroid).
#pragma once
#include <cstddef>
#include <optional>

#include "core/cloud.h"
#include "geometry/neighbours.h"

namespace evorec::geometry {

struct NormalOptions {
  size_t k = 16;  ///< neighbours of a point, itself included
  /// Orientation, in the points' frame (the cloud's origin subtracted): towards `viewpoint`
  /// when set, else away from `away_from`.
  std::optional<Eigen::Vector3d> viewpoint;
  Eigen::Vector3d away_from = Eigen::Vector3d::Zero();
  SearchKind search = SearchKind::kKdTree;  ///< the k-NN search (both exact)
};

/// What EstimateNormals could not do well.
struct NormalStats {
  size_t duplicates = 0;  ///< points identical to an earlier point (they share its normal)
  size_t degenerate = 0;  ///< < 3 distinct neighbours or all on a line: the orientation direction
};

/// Fills cloud.normals with unit normals: the least-variance axis of the k nearest distinct
/// neighbours' scatter, oriented as `options` says. Never yields NaN; identical points are
/// handled once, so 10k copies of one point cost no more than one. A degenerate neighbourhood
/// gets the orientation direction itself (+z where that is zero); non-finite points get +z.
NormalStats EstimateNormals(Cloud& cloud, const NormalOptions& options);

}  // namespace evorec::geometry
