// The scenes of the detect table (bench_detect.cpp) and the hash that tells identical runs.
#include "bench_detect_scene.h"

#include <algorithm>

#include "clutter_fixture.h"  // tests/detect: the built-in database
#include "core/error.h"
#include "core/random.h"
#include "scene/pile.h"

namespace evorec::bench {
namespace {

// A seeded random subset of `n` of the finite points (in their order), the sensor kept.
Cloud Subset(const Cloud& c, size_t n) {
  std::vector<size_t> finite;
  for (size_t i = 0; i < c.size(); ++i)
    if (c.points[i].allFinite()) finite.push_back(i);
  Cloud out = c;
  out.points.clear();
  out.normals.clear();
  std::vector<bool> keep(finite.size(), n >= finite.size());
  if (n < finite.size()) {
    SplitMix64 rng(77);
    std::vector<size_t> idx(finite.size());
    for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    for (size_t i = 0; i < n; ++i) std::swap(idx[i], idx[i + rng.Below(idx.size() - i)]);
    for (size_t i = 0; i < n; ++i) keep[idx[i]] = true;
  }
  for (size_t i = 0; i < finite.size(); ++i)
    if (keep[i]) {
      out.points.push_back(c.points[finite[i]]);
      if (c.has_normals()) out.normals.push_back(c.normals[finite[i]]);
    }
  return out;
}

}  // namespace

// The row's scene: a pile of `instances` of the first five built-in models (the same pile for
// every database size) cut to `points`, or clutter of the database's models rescaled towards it.
scene::Scene MakeDetectScene(const std::string& kind, int instances, size_t points,
                             const std::vector<std::string>& names) {
  if (kind.rfind("pile", 0) == 0) {
    const io::ModelDatabase& all = detect::testing::BuiltinDatabase();
    std::vector<std::string> first;
    for (size_t m = 0; m < 5 && m < all.models.size(); ++m) first.push_back(all.models[m].name);
    scene::PileOptions po;
    po.seed = 14;  // 53 616 points from the depth camera with 5 objects, 46 121 from the laser
    po.objects = size_t(instances);
    po.sensor = kind == "pile-laser" ? scene::PileSensor::kLaser : scene::PileSensor::kDepthCamera;
#if EVOREC_HAVE_BULLET
    scene::Scene sc = scene::MakePile(detect::testing::SceneModels(first), po);
    sc.cloud = Subset(sc.cloud, points);
    return sc;
#else
    Fail(ExitCode::kUnavailable,
         "--scene " + kind + ": this build has no Bullet (libbullet-dev); use --scene clutter");
#endif
  }
  const auto scene_models = detect::testing::SceneModels(names);
  scene::ClutterOptions co;
  co.seed = 2000;
  co.objects = size_t(instances);
  co.plane = true;
  co.noise = 0.001;
  co.points = std::max<size_t>(300, points / size_t(2 * instances));
  scene::Scene sc = scene::MakeClutter(scene_models, co);
  // One rescale of the samples per instance towards the target size (the plane and the
  // occlusion make the cloud's size a smooth but unknown function of it).
  if (!sc.cloud.empty()) {
    co.points =
        std::max<size_t>(300, size_t(double(co.points) * double(points) / double(sc.cloud.size())));
    sc = scene::MakeClutter(scene_models, co);
  }
  return sc;
}

// FNV-1a over every detection's model, pose, score and explained points: equal hashes mean
// the same detections to the bit.
uint64_t DetectionsHash(const std::vector<detect::Detection>& dets) {
  uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const void* p, size_t n) {
    for (size_t i = 0; i < n; ++i)
      h = (h ^ static_cast<const unsigned char*>(p)[i]) * 1099511628211ULL;
  };
  for (const detect::Detection& d : dets) {
    mix(d.model.data(), d.model.size());
    mix(d.pose.R.data(), 9 * sizeof(double));
    mix(d.pose.t.data(), 3 * sizeof(double));
    mix(&d.score, sizeof(double));
    mix(d.scene_points.data(), d.scene_points.size() * sizeof(int));
  }
  return h;
}

}  // namespace evorec::bench
