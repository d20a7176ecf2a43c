// Internal to the pile generator: its bodies, its table and the ground truth it writes.
#pragma once
#include <nlohmann/json.hpp>

#include "scene/physics.h"
#include "scene/pile.h"
#include "scene/scanner.h"

namespace evorec::scene {

/// One body of a pile: a model instance (model set) or a distractor (shape set).
struct PileItem {
  Mesh mesh;        ///< its own frame (a model's: relative to mesh.origin)
  ConvexHull hull;  ///< of the mesh's support points, centred on its centroid
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< the hull's, in the mesh frame
  double radius = 0.0;                                 ///< bounding sphere about the centroid
  const SceneModel* model = nullptr;
  nlohmann::ordered_json shape;  ///< a distractor's description
  Pose pose;                     ///< mesh frame -> scene, settled
};

/// The support plane: a rectangle of z = 0 under the pile.
struct Table {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero(), half = Eigen::Vector2d::Zero();
  double top = 0.0;  ///< highest point of the pile
  std::vector<Eigen::Vector3d> mesh_vertices;
  std::vector<std::array<uint32_t, 3>> faces;
};

/// Surface samples of one body (uniform over its area) and how many the sensor sees: with
/// every body in place (visible), with the others removed (unoccluded).
struct SurfaceCount {
  size_t samples = 0, visible = 0, unoccluded = 0;
};

/// The truth JSON: clutter's schema (objects with model, instance, R, t, T, visible_fraction)
/// plus the rays behind each visible fraction, the distractors, the table, the sensor and the
/// physics. Owners: items in order, then the table.
nlohmann::ordered_json PileTruth(const std::vector<PileItem>& items, const Table& table,
                                 const SettleResult& settled, const Scan& scan,
                                 const std::vector<SurfaceCount>& surfaces, const PileOptions& o);

}  // namespace evorec::scene
