// Shared by the detector tests and the detection experiment: the built-in model set as a model
// database, seeded clutter scenes from src/scene, and matching of detections to ground truth.
#pragma once
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "core/metrics.h"
#include "detect/detector.h"
#include "fitness/backend.h"
#include "io/model_db.h"
#include "scene/models.h"
#include "scene/target.h"

namespace evorec::detect::testing {

inline std::unique_ptr<fitness::Backend> CpuBackend(int threads = 0) {
  fitness::BackendOptions bo;
  bo.kind = fitness::BackendKind::kCpu;
  bo.threads = threads;
  return fitness::CreateBackend(bo);
}

/// Writes the built-in models once into a temporary folder and loads them as a database.
inline const io::ModelDatabase& BuiltinDatabase() {
  static const io::ModelDatabase db = [] {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("evorec_detect_models_" + std::to_string(::getpid()));
    scene::WriteBuiltinModels(dir.string(), true);
    io::ModelDatabase d = io::LoadModelDatabase(dir.string());
    std::filesystem::remove_all(dir);
    return d;
  }();
  return db;
}

inline std::vector<scene::SceneModel> SceneModels(const std::vector<std::string>& names = {}) {
  std::vector<scene::SceneModel> out;
  for (auto& m : scene::BuiltinModels())
    if (names.empty() || std::find(names.begin(), names.end(), m.name) != names.end())
      out.push_back({m.name, m.symmetric, m.mesh});
  return out;
}

/// The tests' seeded clutter scan: `objects` of the built-in models (or of `names`) on a
/// support plane, about `points` points, 1 mm noise.
inline scene::Scene ClutterScene(uint64_t seed, size_t objects, size_t points,
                                 const std::vector<std::string>& names = {}) {
  scene::ClutterOptions co;
  co.seed = seed;
  co.objects = objects;
  co.points = points;
  co.plane = true;
  co.noise = 0.001;
  return scene::MakeClutter(SceneModels(names), co);
}

/// One ground-truth instance.
struct TruthObject {
  std::string model;
  Pose pose;
  double visible_fraction = 0.0;
};

inline std::vector<TruthObject> TruthObjects(const nlohmann::ordered_json& truth) {
  std::vector<TruthObject> out;
  for (const auto& o : truth["objects"]) {
    TruthObject t;
    t.model = o["model"].get<std::string>();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) t.pose.R(r, c) = o["R"][3 * r + c].get<double>();
      t.pose.t[r] = o["t"][r].get<double>();
    }
    t.visible_fraction = o["visible_fraction"].get<double>();
    out.push_back(t);
  }
  return out;
}

/// ADD (ADD-S for symmetric models) of a detection against a truth pose, over the model's points.
inline double PoseError(const io::Model& m, const Pose& est, const Pose& truth) {
  return m.symmetric ? AddS(est, truth, m.cloud.points) : Add(est, truth, m.cloud.points);
}

/// Proposal reach of one instance: ADD (ADD-S) / diameter of the hypothesis of its model closest
/// to its truth pose, among the detections and every rejected hypothesis (the run needs
/// DetectOptions::keep_rejected), whatever verification made of it; +inf when there is none.
/// Below 0.1 the proposals and refinement reached the instance.
/// `lost_turns`: also the verified turns that lost to the pose kept (rejected "turn").
inline double ClosestHypothesis(const io::ModelDatabase& db, const TruthObject& o,
                                const DetectResult& r, bool lost_turns = false) {
  const io::Model& m = *db.Find(o.model);
  double best = std::numeric_limits<double>::infinity();
  for (const auto* list : {&r.detections, &r.rejected})
    for (const Detection& d : *list)
      if (d.model == o.model && (lost_turns || d.rejected != "turn"))
        best = std::min(best, PoseError(m, d.pose, o.pose) / m.diameter);
  return best;
}

/// Counts of a scene's evaluation: instances >= min_visible that were found, and detections
/// that match no instance at all (false positives).
struct Tally {
  int relevant = 0, found = 0, detections = 0, false_positives = 0;
  int ignored = 0;  ///< wrong-pose detections on an instance under min_visible (ambiguous), not FPs
  std::vector<std::string> misses, false_alarms;
};

inline Tally Evaluate(const io::ModelDatabase& db, const std::vector<TruthObject>& truth,
                      const std::vector<Detection>& dets, double min_visible = 0.4) {
  Tally t;
  std::vector<bool> used(dets.size(), false);
  auto matches = [&](const TruthObject& o, const Detection& d) {
    if (d.model != o.model) return false;
    const io::Model* m = db.Find(o.model);
    return PoseError(*m, d.pose, o.pose) < 0.1 * m->diameter;
  };
  for (const TruthObject& o : truth) {
    bool hit = false;
    for (size_t i = 0; i < dets.size(); ++i)
      if (!used[i] && matches(o, dets[i])) used[i] = hit = true;
    if (o.visible_fraction >= min_visible) {
      ++t.relevant;
      if (hit)
        ++t.found;
      else
        t.misses.push_back(o.model + " (visible " + std::to_string(o.visible_fraction) + ")");
    }
  }
  t.detections = int(dets.size());
  for (size_t i = 0; i < dets.size(); ++i) {
    if (used[i]) continue;
    const io::Model* m = db.Find(dets[i].model);
    const Eigen::Vector3d c = dets[i].pose * m->centroid;
    bool on_hidden = false;
    for (const TruthObject& o : truth)
      on_hidden = on_hidden || (o.model == dets[i].model && o.visible_fraction < min_visible &&
                                (o.pose * m->centroid - c).norm() < 0.2 * m->diameter);
    if (on_hidden) {
      ++t.ignored;
      continue;
    }
    ++t.false_positives,
        t.false_alarms.push_back(dets[i].model + " score " + std::to_string(dets[i].score));
  }
  return t;
}

}  // namespace evorec::detect::testing
