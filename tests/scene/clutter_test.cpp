// `clutter` scans: determinism, objects resting on the plane, no interpenetration, and
// visibility bookkeeping.
#include <gtest/gtest.h>

#include <cstring>

#include "scene/degrade.h"
#include "scene/mesh_builder.h"
#include "scene_test_util.h"

namespace evorec::scene {
namespace {

ClutterOptions Small(uint64_t seed) {
  ClutterOptions o;
  o.seed = seed;
  o.objects = 6;
  o.points = 2000;
  o.plane = true;
  o.distractors = 2;
  return o;
}

TEST(Clutter, SameSeedGivesIdenticalCloudAndTruth) {
  const auto models = AllBuiltins();
  const Scene a = MakeClutter(models, Small(4)), b = MakeClutter(models, Small(4));
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  EXPECT_EQ(0, std::memcmp(a.cloud.points.data(), b.cloud.points.data(), a.cloud.size() * sizeof(Point)));
  EXPECT_EQ(a.truth.dump(), b.truth.dump());
}

TEST(Clutter, ObjectsRestOnThePlaneWithoutInterpenetration) {
  const auto models = AllBuiltins();
  for (uint64_t seed : {1, 2, 3}) {
    const Scene s = MakeClutter(models, Small(seed));
    const auto& objects = s.truth["objects"];
    ASSERT_EQ(objects.size(), 6u);
    std::vector<Points> posed;
    std::vector<double> tops;
    for (const auto& o : objects) {
      const SceneModel m = Builtin(o["model"].get<std::string>());
      const Pose pose = TruthPose(o);
      Points p;
      double min_z = 1e9, max_z = -1e9;
      for (const Point& v : m.mesh.vertices) {
        p.push_back(pose * v.cast<double>());
        min_z = std::min(min_z, p.back().z());
        max_z = std::max(max_z, p.back().z());
      }
      EXPECT_NEAR(min_z, 0.0, 1e-6) << "seed " << seed << " " << o["model"];
      posed.push_back(p);
      tops.push_back(max_z);
    }
    // No vertex of one instance inside another's footprint prism (its plane footprint, a convex
    // polygon, up to its top), by more than 1 mm.
    for (size_t a = 0; a < posed.size(); ++a)
      for (size_t b = 0; b < posed.size(); ++b) {
        if (a == b) continue;
        std::vector<Eigen::Vector2d> hull;
        for (const auto& q : objects[b]["footprint"]) hull.emplace_back(q[0].get<double>(), q[1].get<double>());
        ASSERT_GE(hull.size(), 3u);
        for (const auto& p : posed[a]) {
          bool inside = p.z() < tops[b] - 1e-3;
          for (size_t i = 0; i < hull.size() && inside; ++i) {
            const Eigen::Vector2d e = hull[(i + 1) % hull.size()] - hull[i], d = p.head<2>() - hull[i];
            inside = (e.x() * d.y() - e.y() * d.x()) / e.norm() > 1e-3;  // left of a ccw edge
          }
          ASSERT_FALSE(inside) << "seed " << seed << ": instance " << a << " inside " << b;
        }
        // The footprint holds the instance's own vertices (it is their hull).
        if (a == 0)
          for (const auto& p : posed[b])
            for (size_t i = 0; i < hull.size(); ++i) {
              const Eigen::Vector2d e = hull[(i + 1) % hull.size()] - hull[i], d = p.head<2>() - hull[i];
              ASSERT_GE((e.x() * d.y() - e.y() * d.x()) / e.norm(), -1e-6);
            }
      }
  }
}

TEST(Clutter, ObjectsHideEachOther) {
  // Over a few dense scenes seen at 45 degrees, some instances lose part of what they would show
  // alone to the objects in front of them.
  size_t occluded = 0, total = 0;
  for (uint64_t seed : {1, 2, 3}) {
    ClutterOptions o = Small(seed);
    o.objects = 8;
    const Scene scene = MakeClutter(AllBuiltins(), o);
    for (const auto& obj : scene.truth["objects"]) {
      ++total;
      occluded += obj["visible_fraction"].get<double>() < 0.9 * obj["unoccluded_fraction"].get<double>();
    }
  }
  EXPECT_GE(occluded, 3u) << "of " << total;
}

TEST(Clutter, VisibilityIsBookkeptPerInstance) {
  const Scene s = MakeClutter(AllBuiltins(), Small(5));
  size_t object_points = 0;
  for (const auto& o : s.truth["objects"]) {
    const double v = o["visible_fraction"].get<double>(), u = o["unoccluded_fraction"].get<double>();
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, u + 1e-12) << "others can only hide more";
    EXPECT_LT(u, 0.75) << "a solid never shows most of its surface";
    object_points += o["visible_points"].get<size_t>();
  }
  size_t plane_points = 0;
  for (const Point& p : s.cloud.points) plane_points += std::abs(p.z()) < 1e-6 ? 1 : 0;
  EXPECT_GT(plane_points, 1000u);
  EXPECT_GT(object_points, 1000u);
  EXPECT_LE(object_points, s.cloud.size());
}

}  // namespace
}  // namespace evorec::scene
