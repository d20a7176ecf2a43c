// Piles: same bytes per seed, bodies at rest on the plane and apart, visible fractions that the
// ray casting reproduces, the depth camera's organized image.
#include "scene/pile.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "io/organized_pcd.h"
#include "scene/physics.h"
#include "scene/raycast.h"
#include "scene/sampling.h"
#include "scene/scanner.h"
#include "scene_test_util.h"

namespace evorec::scene {
namespace {

Scene Pile(uint64_t seed, PileSensor sensor, size_t objects = 5, size_t distractors = 2) {
  PileOptions o;
  o.seed = seed;
  o.sensor = sensor;
  o.objects = objects;
  o.distractors = distractors;
  return MakePile(AllBuiltins(), o);
}

const SceneModel& ModelNamed(const std::vector<SceneModel>& models, const std::string& name) {
  for (const auto& m : models)
    if (m.name == name) return m;
  throw std::runtime_error("no model " + name);
}

std::vector<Eigen::Vector3d> Placed(const SceneModel& m, const Pose& p) {
  std::vector<Eigen::Vector3d> out;
  for (const Point& v : m.mesh.vertices) out.push_back(p * v.cast<double>());
  return out;
}

// The vertices and 3000 surface samples: a box's face resting on a corner has no vertex there.
std::vector<Eigen::Vector3d> SurfacePoints(const SceneModel& m, const Pose& p) {
  std::vector<Eigen::Vector3d> out = Placed(m, p);
  Rng rng(5);
  for (const auto& x : SampleSurface(m.mesh, 3000, rng).points) out.push_back(p * x);
  return out;
}

double MeanVisible(const Scene& s) {
  double sum = 0;
  for (const auto& o : s.truth["objects"]) sum += o["visible_fraction"].get<double>();
  return sum / double(s.truth["objects"].size());
}

// A lower sensor sees the objects in front of one another: less of each is visible.
TEST(Pile, ALowerSensorHidesMore) {
  double open = 0, crowded = 0;
  for (uint64_t seed : {2, 5, 8}) {
    PileOptions o;
    o.seed = seed;
    o.objects = 6;
    o.distractors = 2;
    o.sensor = PileSensor::kLaser;
    open += MeanVisible(MakePile(AllBuiltins(), o));
    o.elevation_min_deg = 8, o.elevation_max_deg = 15;
    crowded += MeanVisible(MakePile(AllBuiltins(), o));
  }
  EXPECT_LT(crowded, open - 0.2) << "15-45 deg " << open / 3 << ", 8-15 deg " << crowded / 3;
}

TEST(Pile, BadElevationsAreUsageErrors) {
  for (auto set : {+[](PileOptions& o) { o.elevation_min_deg = std::nan(""); },
                   +[](PileOptions& o) { o.elevation_min_deg = 2; },
                   +[](PileOptions& o) { o.elevation_min_deg = 50, o.elevation_max_deg = 40; },
                   +[](PileOptions& o) { o.elevation_max_deg = 90; }}) {
    PileOptions o;
    set(o);
    try {
      MakePile(AllBuiltins(), o);
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kUsage) << e.what();
    }
  }
}

TEST(Pile, SameSeedSameBytesOtherSeedOtherPile) {
  for (PileSensor s : {PileSensor::kLaser, PileSensor::kDepthCamera}) {
    const Scene a = Pile(3, s), b = Pile(3, s), c = Pile(4, s);
    const auto bytes = [](const Scene& x) {
      return x.width ? io::EncodeOrganizedPcd(x.cloud, x.width, x.height)
                     : io::EncodeCloud(x.cloud, io::Format::kPcdBinary);
    };
    EXPECT_EQ(bytes(a), bytes(b));
    EXPECT_EQ(a.truth.dump(), b.truth.dump());
    EXPECT_NE(a.truth["objects"].dump(), c.truth["objects"].dump());
  }
}

// Every instance's mesh lies on or above the plane, no point of one lies more than 2 mm inside
// another's hull, and each rests on the plane or touches another body (within 3 mm either way).
TEST(Pile, BodiesRestOnThePlaneAndDoNotInterpenetrate) {
  const std::vector<SceneModel> models = AllBuiltins();
  for (uint64_t seed : {1, 3, 7}) {
    const Scene s = Pile(seed, PileSensor::kLaser, 5, 0);
    // at_rest is not asserted: about one pile in ten still creeps by ~2 mm per 0.5 s at the end
    // of the 30 s budget (physics_test checks rest on simple bodies); the truth is the pose then.
    EXPECT_LT(s.truth["physics"]["max_penetration_m"].get<double>(), 0.002);
    std::vector<std::vector<Eigen::Vector3d>> verts;
    std::vector<ConvexHull> hulls;
    for (const auto& o : s.truth["objects"]) {
      const SceneModel& m = ModelNamed(models, o["model"]);
      verts.push_back(SurfacePoints(m, TruthPose(o)));
      hulls.push_back(SupportHull(Placed(m, TruthPose(o))));
    }
    for (size_t i = 0; i < verts.size(); ++i) {
      double low = 1e9, nearest = 1e9;
      for (const auto& v : verts[i]) low = std::min(low, v.z());
      EXPECT_GT(low, -0.0015) << "seed " << seed << " object " << i;
      for (size_t j = 0; j < verts.size(); ++j) {
        if (j == i) continue;
        for (const auto& v : verts[i]) {
          const double d = HullDistance(hulls[j], v);
          EXPECT_GT(d, -0.002) << "seed " << seed << ": object " << i << " inside " << j;
          nearest = std::min(nearest, d);
        }
        for (const auto& v : verts[j]) nearest = std::min(nearest, HullDistance(hulls[i], v));
      }
      EXPECT_TRUE(low < 0.002 || nearest < 0.003)
          << "seed " << seed << " object " << i << " floats: " << low << " " << nearest;
    }
  }
}

// Recomputed here from the truth alone (poses, table, sensor) with other samples and a scene
// of its own: each instance's visible and unoccluded surface, and its unoccluded rays.
TEST(Pile, VisibleFractionsMatchTheRayCasting) {
  const std::vector<SceneModel> models = AllBuiltins();
  const Scene s = Pile(5, PileSensor::kDepthCamera, 5, 0);
  const auto& sensor = s.truth["sensor"];
  Viewpoint view;
  for (int k = 0; k < 3; ++k)
    view.origin[k] = sensor["origin"][k], view.look_at[k] = sensor["look_at"][k];
  const DepthCameraParams cam;
  RayCaster all;
  const auto& objects = s.truth["objects"];
  for (size_t i = 0; i < objects.size(); ++i) {
    const SceneModel& m = ModelNamed(models, objects[i]["model"]);
    all.Add(Placed(m, TruthPose(objects[i])), m.mesh.faces, uint32_t(i));
  }
  const auto& plane = s.truth["plane"];
  const double cx = plane["centre"][0], cy = plane["centre"][1], hx = plane["half_size"][0],
               hy = plane["half_size"][1];
  all.Add(
      {{cx - hx, cy - hy, 0}, {cx + hx, cy - hy, 0}, {cx + hx, cy + hy, 0}, {cx - hx, cy + hy, 0}},
      {{0, 1, 2}, {0, 2, 3}}, uint32_t(objects.size()));
  all.Build();
  size_t partly_hidden = 0;
  for (size_t i = 0; i < objects.size(); ++i) {
    const auto& o = objects[i];
    const double vf = o["visible_fraction"], sf = o["surface_fraction"];
    ASSERT_GE(vf, 0.0);
    ASSERT_LE(vf, 1.0);
    EXPECT_LE(sf, vf);
    EXPECT_LE(o["points"].get<size_t>(), o["visible_rays"].get<size_t>());
    partly_hidden += vf < 0.95 ? 1 : 0;
    const SceneModel& m = ModelNamed(models, o["model"]);
    const Pose pose = TruthPose(o);
    Rng rng(77);
    size_t seen = 0, unoccluded = 0, n = 0;
    for (const auto& x : SampleSurface(m.mesh, 4000, rng).points) {
      const Eigen::Vector3d p = pose * x, d = p - view.origin;
      ++n;
      if (!CameraSees(view, cam, p)) continue;
      const double limit = d.norm() * (1 - 1e-9) - 1e-6;
      if (all.Blocked(view.origin, d.normalized(), limit, uint32_t(i))) continue;
      ++unoccluded;
      seen += all.Blocked(view.origin, d.normalized(), limit) ? 0 : 1;
    }
    ASSERT_GT(unoccluded, 100u);
    EXPECT_NEAR(vf, double(seen) / double(unoccluded), 0.05) << o["model"];
    EXPECT_NEAR(sf, double(seen) / double(n), 0.03) << o["model"];
    // Unoccluded rays: the camera's rays that meet the instance when it is alone.
    RayCaster alone;
    alone.Add(Placed(m, pose), m.mesh.faces, 0);
    alone.Build();
    const SensorFrame f = FrameOf(view);
    size_t hits = 0;
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const Eigen::Vector3d dir = (f.forward + (x + 0.5 - cam.width / 2.0) / cam.fx * f.right +
                                     (y + 0.5 - cam.height / 2.0) / cam.fy * f.down)
                                        .normalized();
        hits += alone.Nearest(view.origin, dir).Hit() ? 1 : 0;
      }
    EXPECT_EQ(hits, o["unoccluded_rays"].get<size_t>()) << o["model"];
  }
  EXPECT_GT(partly_hidden, 0u);
  const Scene one = Pile(5, PileSensor::kLaser, 1, 0);
  EXPECT_DOUBLE_EQ(one.truth["objects"][0]["visible_fraction"].get<double>(), 1.0);
}

TEST(Pile, DepthCameraGivesAnOrganizedImageWithMissingPixels) {
  const Scene s = Pile(2, PileSensor::kDepthCamera);
  ASSERT_EQ(s.width, 640u);
  ASSERT_EQ(s.height, 480u);
  ASSERT_EQ(s.cloud.size(), 640u * 480u);
  size_t finite = 0;
  for (const Point& p : s.cloud.points) finite += p.allFinite() ? 1 : 0;
  EXPECT_EQ(finite, s.truth["points"].get<size_t>());
  EXPECT_GT(finite, 10000u);
  EXPECT_LT(finite, s.cloud.size());
  ASSERT_TRUE(s.cloud.sensor_origin.has_value());
  const std::string pcd = io::EncodeOrganizedPcd(s.cloud, s.width, s.height);
  EXPECT_NE(pcd.find("WIDTH 640\nHEIGHT 480\n"), std::string::npos);
  const Scene laser = Pile(2, PileSensor::kLaser);
  EXPECT_EQ(laser.width, 0u);
  for (const Point& p : laser.cloud.points) ASSERT_TRUE(p.allFinite());
}

int ExitOf(const std::vector<SceneModel>& models, const PileOptions& o) {
  try {
    MakePile(models, o);
  } catch (const Error& e) {
    return int(e.code());
  }
  return 0;
}

TEST(Pile, BadCountsAreUsageErrorsAndAnEmptyDatabaseADataError) {
  PileOptions o;
  o.objects = 0;
  EXPECT_EQ(ExitOf(AllBuiltins(), o), 64);
  o.objects = 31;
  EXPECT_EQ(ExitOf(AllBuiltins(), o), 64);
  o.objects = 3;
  o.distractors = 31;
  EXPECT_EQ(ExitOf(AllBuiltins(), o), 64);
  EXPECT_EQ(ExitOf({}, PileOptions{}), 65);
}

}  // namespace
}  // namespace evorec::scene
