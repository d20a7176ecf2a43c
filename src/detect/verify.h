// Hypothesis verification: how well a posed model explains the scene, with visibility,
// robust truncation, occlusion and free-space reasoning, all on the CPU in double precision.
#pragma once
#include <atomic>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"
#include "detect/grid_index.h"
#include "detect/range_image.h"

namespace evorec::detect {

/// The evidence for one hypothesis.
struct Evidence {
  size_t points = 0;             ///< model points evaluated
  size_t visible = 0;            ///< facing the sensor
  size_t occluded = 0;           ///< visible but hidden behind observed surface (not counted)
  size_t unobserved = 0;         ///< visible, steep, and no return around it at all (not counted)
  size_t inliers = 0;            ///< visible points within tau of the scene
  size_t free_space = 0;         ///< visible points the sensor should have seen but saw through
  double fitness = 0.0;          ///< mean min(d^2, tau^2) over the expected points
                                 ///< (visible - occluded - unobserved)
  double rmse = 0.0;             ///< over the inliers (m)
  double inlier_fraction = 0.0;  ///< inliers / expected
  double clutter = 0;  ///< unexplained scene points within clutter_radius of the posed model
                       ///< (weighted by segment, see VerifyContext::segments)
  double clutter_fraction = 0.0;  ///< clutter / explained scene points
  double score = 0.0;  ///< in [0, 1]: sum over inliers of (1 - d^2/tau^2) / expected, minus the
                       ///< free-space fraction and clutter_weight * clutter_fraction
  std::vector<int> explained;  ///< scene points within tau of the posed model, sorted
};

struct VerifyContext {
  const std::vector<Point>* scene = nullptr;  ///< the points hypotheses must explain
  const GridIndex* grid = nullptr;            ///< over *scene, cell >= tau
  const RangeImage* range = nullptr;          ///< full observed scene; null without a known sensor
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  double tau = 0.01;
  double clutter_radius = 0.025;             ///< m; 0 disables the clutter term
  const std::vector<int>* labels = nullptr;  ///< connected component of each scene point: clutter
                                             ///< counts only the explained points' components
  double clutter_weight = 0.5;
  /// A model point is expected to be seen when the cosine between its normal and the ray to
  /// the sensor exceeds this: scanners return nothing at grazing incidence, so such points
  /// are neither evidence nor free-space violations.
  double min_facing = 0.0;
  /// A model point seen at a cosine of incidence under this, where the sensor returned nothing
  /// in its neighbourhood of the range image, is not expected either: steep surfaces lose their
  /// returns well before grazing (a depth camera's beyond ~75 degrees), so a missing return
  /// there says nothing. 0 = off.
  double unobserved_cos = 0.0;
  /// Smooth-surface segment of each scene point (SmoothSegments); null = every unexplained
  /// nearby point is clutter, else it weighs its segment's share of the explained points.
  const std::vector<int>* segments = nullptr;
  /// When set, every Verify call adds its thread's CPU time (ns) here (the stage profile).
  std::atomic<int64_t>* cpu_ns = nullptr;
  /// Scene normals (oriented towards the sensor), one per scene point. With them and
  /// continuation_radius > 0, an unexplained point within clutter_radius of the shell model is
  /// clutter only where the scene surface that the model explains as its own runs on smoothly
  /// into it (detect/continuation.cpp): the seeds are the explained points whose normal is
  /// within acos(continuation_cos) of the posed model's nearest point's; a path runs from one
  /// to the point in steps of at most continuation_step over unexplained and explained points,
  /// each step turning the normals no more than a surface curved with radius
  /// continuation_radius does over its length (plus 15 degrees of noise) and staying within
  /// continuation_step_tol of the arc (along the mean normal). So a face, a horse's body or a
  /// mallet's head running on past a small model posed on it is clutter, curved or not, while
  /// a neighbour touching the object meets it at a crease or a depth step and is not. Points
  /// whose normal is more than acos(veil_cos) from their ray (flying pixels at depth edges,
  /// surfaces seen edge-on) join only points seen edge-on too.
  const std::vector<Point>* normals = nullptr;
  /// The support plane's points that the scene preparation removed (may be null), indexed, and
  /// the plane (support_normal . p + support_d = 0, the normal towards the sensor). With the
  /// continuation rule, where the posed model's surface lies in the plane (within
  /// continuation_tol and three standard deviations of the support points around it, normal
  /// within 20 degrees of the plane's), the support points within
  /// clutter_radius are clutter too: the plane is observed surface, and a hypothesis lying in
  /// it explains the plane's leftovers (a depth camera's far table, whose quantisation steps
  /// survive the plane removal) whose continuation the removal would otherwise hide. An object
  /// standing on the plane meets it at a crease, so its surface does not lie in it.
  const GridIndex* support = nullptr;
  const std::vector<Point>* support_points = nullptr;
  Eigen::Vector3d support_normal = Eigen::Vector3d::UnitZ();
  double support_d = 0.0;
  double continuation_cos = 0.0;
  double continuation_tol = 0.0;
  double continuation_radius = 0.0;  ///< m; 0 = the continuation rule is off
  double continuation_step = 0.0;    ///< m
  double continuation_step_tol = 0.0;  ///< m: a step's offset from the arc
  double veil_cos = 0.0;
};

/// Evaluates `model` (with normals) under `pose` against the context's scene.
/// `shell_model` (a sparser copy of the model, may be null) probes for clutter: scene points
/// near the posed model that it does not explain (a small model inside a larger object).
Evidence Verify(const Cloud& model, const Pose& pose, const VerifyContext& ctx,
                const Cloud* shell_model = nullptr);

/// |a ∩ b| for sorted index lists.
size_t Overlap(const std::vector<int>& a, const std::vector<int>& b);

}  // namespace evorec::detect
