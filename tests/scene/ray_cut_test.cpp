// The ray-cut occlusion: a board hides exactly the points behind it seen from the sensor, the
// requested fraction of them, the same for the same seed, with its truth.
#include "scene/ray_cut.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "scene/random.h"
#include "scene_test_util.h"

namespace evorec::scene {
namespace {

// Whether the segment origin -> p passes through triangle (a, b, c) (Moller-Trumbore).
bool SegmentHits(const Eigen::Vector3d& o, const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                 const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d d = p - o, e1 = b - a, e2 = c - a, h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-15) return false;
  const Eigen::Vector3d s = o - a;
  const double u = s.dot(h) / det;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) / det, t = e2.dot(q) / det;
  return u >= 0 && v >= 0 && u + v <= 1 && t > 0 && t < 1;
}

bool BehindBoard(const Eigen::Vector3d& o, const Eigen::Vector3d& p,
                 const std::vector<Eigen::Vector3d>& b) {
  return SegmentHits(o, p, b[0], b[1], b[2]) || SegmentHits(o, p, b[0], b[2], b[3]);
}

TEST(RayCut, HidesExactlyThePointsBehindTheBoard) {
  Rng rng(5);
  Points points;
  for (int i = 0; i < 2000; ++i)
    points.emplace_back(rng.Uniform(-0.1, 0.1), rng.Uniform(-0.08, 0.08), rng.Uniform(-0.05, 0.05));
  const Eigen::Vector3d origin(0.05, -0.02, 0.6), look_at(0, 0, 0), up(0, 1, 0);
  for (double f : {0.2, 0.6, 0.8})
    for (double angle : {0.0, 1.3, 4.0}) {
      const RayCut cut = RayCutKeep(points, origin, look_at, up, f, angle);
      EXPECT_EQ(points.size() - cut.keep.size(), size_t(std::llround(f * 2000)));
      ASSERT_EQ(cut.board.size(), 4u);
      std::vector<char> kept(points.size(), 0);
      for (size_t i : cut.keep) kept[i] = 1;
      for (size_t i = 0; i < points.size(); ++i)
        ASSERT_EQ(BehindBoard(origin, points[i], cut.board), !kept[i])
            << "point " << i << " f " << f;
      // The board lies between the sensor and every point.
      const Eigen::Vector3d axis = (look_at - origin).normalized();
      for (const auto& v : cut.board) EXPECT_LT((v - origin).dot(axis), 0.5);
    }
  EXPECT_TRUE(RayCutKeep(points, origin, look_at, up, 0.0, 1.0).board.empty());
  EXPECT_EQ(RayCutKeep(points, origin, look_at, up, 0.0, 1.0).keep.size(), points.size());
}

TEST(RayCut, TargetIsSeededWithItsVisibleFractionAndBoard) {
  const SceneModel m = Builtin("burner");
  TargetOptions o;
  o.seed = 12;
  o.occlusion = 0.6;
  o.occlusion_model = OcclusionModel::kRay;
  const Scene a = MakeTarget(m, o), b = MakeTarget(m, o);
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  EXPECT_EQ(
      std::memcmp(a.cloud.points.data(), b.cloud.points.data(), a.cloud.size() * sizeof(Point)), 0);
  EXPECT_EQ(a.truth.dump(), b.truth.dump());
  EXPECT_EQ(a.cloud.size(), 1600u);
  EXPECT_DOUBLE_EQ(a.truth["objects"][0]["visible_fraction"].get<double>(), 0.4);
  const auto& d = a.truth["degradations"];
  EXPECT_EQ(d["occlusion_model"], "ray");
  EXPECT_FALSE(d.contains("occlusion_axis"));
  ASSERT_EQ(d["occluder"]["vertices"].size(), 4u);
  ASSERT_EQ(d["occluder"]["faces"].size(), 2u);
  // Every kept point is in front of the board's shadow, every removed one (of the same sample
  // unoccluded) behind it.
  std::vector<Eigen::Vector3d> board;
  for (const auto& v : d["occluder"]["vertices"]) board.emplace_back(v[0], v[1], v[2]);
  const Eigen::Vector3d origin(d["occluder"]["origin"][0], d["occluder"]["origin"][1],
                               d["occluder"]["origin"][2]);
  for (const Point& p : a.cloud.points) ASSERT_FALSE(BehindBoard(origin, p.cast<double>(), board));
  o.occlusion = 0.0;
  size_t behind = 0;
  for (const Point& p : MakeTarget(m, o).cloud.points)
    behind += BehindBoard(origin, p.cast<double>(), board);
  EXPECT_EQ(behind, 2400u);
  // Another seed turns the board's edge; the pose and samples streams are those of the slab.
  o.occlusion = 0.6;
  o.seed = 13;
  EXPECT_NE(MakeTarget(m, o).truth["degradations"]["occluder"].dump(), d["occluder"].dump());
  o.occlusion_model = OcclusionModel::kSlab;
  o.seed = 12;
  const Scene slab = MakeTarget(m, o);
  EXPECT_EQ(slab.truth["objects"][0]["R"], a.truth["objects"][0]["R"]);
  EXPECT_FALSE(slab.truth["degradations"].contains("occluder"));
}

TEST(RayCut, WithTheSensorItCutsTheVisibleView) {
  const SceneModel m = Builtin("mug");
  TargetOptions o;
  o.seed = 4;
  o.sensor = true;
  const size_t seen = MakeTarget(m, o).cloud.size();
  o.occlusion = 0.5;
  o.occlusion_model = OcclusionModel::kRay;
  const Scene s = MakeTarget(m, o);
  EXPECT_EQ(s.cloud.size(), seen - size_t(std::llround(0.5 * double(seen))));
  EXPECT_NEAR(s.truth["objects"][0]["visible_fraction"].get<double>(),
              double(s.cloud.size()) / 4000.0, 1e-12);
}

}  // namespace
}  // namespace evorec::scene
