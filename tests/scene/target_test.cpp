// `target` scans: determinism, pose ground truth, occlusion fraction, noise statistics and
// the sensor's removal of back faces.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>
#include <tuple>

#include "core/error.h"
#include "geometry/voxel.h"
#include "scene/degrade.h"
#include "scene/mesh_builder.h"
#include "scene/sampling.h"
#include "scene/sensor.h"
#include "scene_test_util.h"

namespace evorec::scene {
namespace {

bool SameBytes(const Cloud& a, const Cloud& b) {
  return a.size() == b.size() &&
         std::memcmp(a.points.data(), b.points.data(), a.size() * sizeof(Point)) == 0;
}

TEST(Target, SameSeedGivesIdenticalCloudAndTruth) {
  TargetOptions o;
  o.seed = 7;
  o.noise = 0.003;
  o.occlusion = 0.3;
  o.sensor = true;
  o.dropout = 0.1;
  const SceneModel mug = Builtin("mug");
  const Scene a = MakeTarget(mug, o), b = MakeTarget(mug, o);
  EXPECT_TRUE(SameBytes(a.cloud, b.cloud));
  EXPECT_EQ(a.truth.dump(), b.truth.dump());
  o.seed = 8;
  EXPECT_FALSE(SameBytes(a.cloud, MakeTarget(mug, o).cloud));
}

TEST(Target, TruthPoseMapsTheCloudBackOntoTheModel) {
  for (const char* name : {"mug", "box_bar", "ewer"}) {
    TargetOptions o;
    o.seed = 3;
    const SceneModel m = Builtin(name);
    const Scene s = MakeTarget(m, o);
    ASSERT_EQ(s.cloud.size(), 4000u);
    const Pose inv = TruthPose(s.truth["objects"][0]).Inverse();
    Bounds b = ComputeBounds(m.mesh.vertices);
    for (const Point& p : s.cloud.points) {
      const Eigen::Vector3d q = inv * p.cast<double>();
      ASSERT_TRUE(((q - b.min).array() > -1e-5).all() && ((b.max - q).array() > -1e-5).all()) << name;
    }
    const Eigen::Vector3d shift = TruthPose(s.truth["objects"][0]) * SurfaceCentroid(m.mesh) - SurfaceCentroid(m.mesh);
    EXPECT_LE(shift.cwiseAbs().maxCoeff(), 0.1 + 1e-12) << "translation within +-0.1 m";
  }
}

TEST(Target, OcclusionRemovesTheRequestedTopFraction) {
  // Tolerance: the removed fraction is round(F * n) / n, so within 1/n (< 0.1 %) of F; the
  // stated contract is +-2 %.
  const SceneModel m = Builtin("horse");
  for (double f : {0.2, 0.4, 0.6, 0.8})
    for (int axis = 0; axis < 3; ++axis) {
      TargetOptions o;
      o.seed = 11;
      o.occlusion = f;
      o.occlusion_axis = axis;
      const Scene s = MakeTarget(m, o);
      const double removed = 1.0 - double(s.cloud.size()) / 4000.0;
      EXPECT_NEAR(removed, f, 0.02);
      EXPECT_NEAR(s.truth["objects"][0]["visible_fraction"].get<double>(), 1.0 - f, 0.02);
      // Every kept point lies below every removed one along the axis.
      o.occlusion = 0.0;
      const Scene full = MakeTarget(m, o);
      std::vector<float> all;
      for (const Point& p : full.cloud.points) all.push_back(p[axis]);
      std::sort(all.begin(), all.end());
      const float cut = all[s.cloud.size() - 1];
      for (const Point& p : s.cloud.points) ASSERT_LE(p[axis], cut);
    }
}

TEST(Target, UniformNoiseHasTheRequestedRangeAndSpread) {
  const SceneModel m = Builtin("mallet");
  for (double range : {0.001, 0.002, 0.005, 0.01}) {
    TargetOptions o;
    o.seed = 5;
    const Scene clean = MakeTarget(m, o);
    o.noise = range;
    const Scene noisy = MakeTarget(m, o);
    ASSERT_EQ(clean.cloud.size(), noisy.cloud.size());
    double sum = 0, sum2 = 0, max_abs = 0;
    size_t n = 0;
    for (size_t i = 0; i < clean.cloud.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const double d = double(noisy.cloud.points[i][k]) - double(clean.cloud.points[i][k]);
        sum += d;
        sum2 += d * d;
        max_abs = std::max(max_abs, std::abs(d));
        ++n;
      }
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_LE(max_abs, range * (1 + 1e-4) + 1e-6);  // float rounding of the coordinates
    EXPECT_NEAR(sd, range / std::sqrt(3.0), 0.05 * range / std::sqrt(3.0));
    EXPECT_NEAR(mean, 0.0, 0.05 * range);
  }
}

TEST(Target, GaussianNoiseActsAlongTheRayWithTheRequestedSigma) {
  const SceneModel m = Builtin("burner");
  TargetOptions o;
  o.seed = 9;
  o.sensor = true;
  const Scene clean = MakeTarget(m, o);
  o.noise = 0.002;
  o.noise_kind = NoiseKind::kGaussian;
  const Scene noisy = MakeTarget(m, o);
  ASSERT_EQ(clean.cloud.size(), noisy.cloud.size());
  const Eigen::Vector3d origin = *clean.cloud.sensor_origin;
  double sum2 = 0, perp = 0;
  for (size_t i = 0; i < clean.cloud.size(); ++i) {
    const Eigen::Vector3d p = clean.cloud.points[i].cast<double>(), q = noisy.cloud.points[i].cast<double>();
    const Eigen::Vector3d ray = (p - origin).normalized();
    const double along = (q - p).dot(ray);
    sum2 += along * along;
    perp = std::max(perp, ((q - p) - along * ray).norm());
  }
  const double sd = std::sqrt(sum2 / double(clean.cloud.size()));
  EXPECT_NEAR(sd, 0.002, 0.1 * 0.002);
  EXPECT_LT(perp, 1e-5);  // only float rounding off the ray
}

TEST(Target, SensorKeepsAboutHalfOfAConvexShape) {
  // A sphere of radius r seen from distance d shows a cap of (1 - r/d) / 2 of its surface:
  // 0.458 at r = 0.05, d = 0.6; the contract is 0.5 +- 0.1.
  SceneModel sphere{"sphere", true, Ellipsoid({0, 0, 0.05}, Eigen::Vector3d::Constant(0.05), 96)};
  for (uint64_t seed : {1, 2, 3}) {
    TargetOptions o;
    o.seed = seed;
    o.sensor = true;
    o.points = 6000;
    const double visible = MakeTarget(sphere, o).truth["objects"][0]["visible_fraction"].get<double>();
    EXPECT_NEAR(visible, 0.5, 0.1) << "seed " << seed;
    EXPECT_NEAR(visible, (1 - 0.05 / 0.6) / 2, 0.03) << "seed " << seed;
  }
}

TEST(Target, RangeImageKeepsAtMostOnePointPerBin) {
  const SceneModel m = Builtin("ewer");
  TargetOptions o;
  o.sensor = true;
  o.points = 20000;
  o.sensor_params.width = 64;  // coarse bins: many samples share one
  o.sensor_params.height = 48;
  const Scene all = MakeTarget(m, o);
  o.range_image = true;
  const Scene image = MakeTarget(m, o);
  EXPECT_LT(image.cloud.size(), all.cloud.size() / 2);
  RangeSensor sensor = o.sensor_params;  // as MakeTarget places it
  sensor.origin = *image.cloud.sensor_origin;
  sensor.look_at = SurfaceCentroid(m.mesh);
  sensor.up = Eigen::Vector3d::UnitY();
  const SensorImage bins(sensor);
  std::set<int64_t> seen;
  for (const Point& p : image.cloud.points) EXPECT_TRUE(seen.insert(bins.Bin(p.cast<double>())).second);
}

TEST(Target, SensorKeepsOnlyCubeFacesTurnedTowardIt) {
  const SceneModel m = Builtin("box_cube");
  for (uint64_t seed : {1, 2, 3, 4}) {
    TargetOptions o;
    o.seed = seed;
    o.sensor = true;
    const Scene s = MakeTarget(m, o);
    EXPECT_GT(s.cloud.size(), 300u);
    const Pose pose = TruthPose(s.truth["objects"][0]);
    const Eigen::Vector3d origin_model = pose.Inverse() * *s.cloud.sensor_origin;
    for (const Point& p : s.cloud.points) {
      const Eigen::Vector3d c = pose.Inverse() * p.cast<double>() - Eigen::Vector3d(0, 0, 0.05);
      // On an edge a point lies on two faces; one of them must face the sensor.
      bool facing = false;
      for (int axis = 0; axis < 3; ++axis) {
        if (std::abs(c[axis]) < 0.05 - 1e-5) continue;
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();
        normal[axis] = c[axis] > 0 ? 1 : -1;
        facing = facing || normal.dot(origin_model - (c + Eigen::Vector3d(0, 0, 0.05))) > 0.0;
      }
      ASSERT_TRUE(facing) << "a back-facing point survived (seed " << seed << ")";
    }
  }
}

TEST(Target, SensorHidesTheMugsOuterWallFromAboveAndItsFloorFromTheSide) {
  const SceneModel m = Builtin("mug");
  TargetOptions o;
  o.sensor = true;
  o.pose = Pose();
  o.sensor_origin = Eigen::Vector3d(0, 0, 0.7);
  const Scene above = MakeTarget(m, o);
  size_t floor = 0;
  for (const Point& p : above.cloud.points) {
    const double r = std::hypot(p.x(), p.y());
    const bool handle = p.x() > 0.03 && std::abs(p.y()) < 0.007;
    ASSERT_FALSE(!handle && r > 0.0405 && p.z() < 0.0949) << "outer wall seen from above";
    floor += std::abs(p.z() - 0.006) < 1e-6 ? 1 : 0;
  }
  EXPECT_GT(floor, 100u) << "the inner floor is in plain view from above";
  o.sensor_origin = Eigen::Vector3d(0, -0.7, 0.05);
  const Scene side = MakeTarget(m, o);
  for (const Point& p : side.cloud.points)
    ASSERT_FALSE(std::abs(p.z() - 0.006) < 1e-6 && std::hypot(p.x(), p.y()) < 0.036)
        << "inner floor seen through the wall";
}

TEST(Sensor, BinnedRayCastMatchesBruteForce) {
  // Oracle: every triangle of the posed mesh tested against the ray, without the image bins.
  Rng rng(21);
  for (const char* name : {"horse", "ewer", "box_book"}) {
    const SceneModel m = Builtin(name);
    RangeSensor sensor;
    sensor.origin = Eigen::Vector3d(0.1, -0.4, 0.35);
    sensor.look_at = Eigen::Vector3d(0, 0, 0.08);
    sensor.width = 160;
    sensor.height = 120;
    SensorImage image(sensor);
    Points vertices;
    for (const Point& v : m.mesh.vertices) vertices.push_back(v.cast<double>());
    image.AddTriangles(vertices, m.mesh.faces, 0);
    const auto samples = SampleSurface(m.mesh, 1500, rng);
    size_t visible = 0;
    for (size_t i = 0; i < samples.points.size(); ++i) {
      const Eigen::Vector3d& p = samples.points[i];
      const Eigen::Vector3d d = p - sensor.origin;
      const double range = d.norm();
      bool blocked = false;
      for (const auto& f : m.mesh.faces) {
        const Eigen::Vector3d a = vertices[f[0]], e1 = vertices[f[1]] - a, e2 = vertices[f[2]] - a;
        const Eigen::Vector3d dir = d / range, h = dir.cross(e2);
        const double det = e1.dot(h);
        if (std::abs(det) < 1e-18) continue;
        const Eigen::Vector3d sv = sensor.origin - a;
        const double u = sv.dot(h) / det;
        const Eigen::Vector3d q = sv.cross(e1);
        const double v = dir.dot(q) / det, t = e2.dot(q) / det;
        if (u >= 0 && v >= 0 && u + v <= 1 && t > 0 && t < range - 1e-6 - 1e-9 * range) blocked = true;
      }
      const Occlusion occ = image.Query(p, 0);
      ASSERT_TRUE(occ.in_view) << name;
      ASSERT_EQ(occ.by_self, blocked) << name << " sample " << i;
      visible += blocked ? 0 : 1;
    }
    EXPECT_GT(visible, 150u) << name;
    EXPECT_LT(visible, 1350u) << name;
  }
}

TEST(Target, CloudOnlyModelsGiveASubsetOfTheirPointsAndNoSensor) {
  SceneModel cloud{"cloud", false, {}};
  Rng rng(2);
  for (int i = 0; i < 1000; ++i)
    cloud.mesh.vertices.push_back(Point(float(rng.Uniform()), float(rng.Uniform()), float(rng.Uniform())) * 0.1f);
  TargetOptions o;
  o.pose = Pose();
  o.points = 600;
  const Scene s = MakeTarget(cloud, o);
  ASSERT_EQ(s.cloud.size(), 600u);
  std::set<std::tuple<float, float, float>> distinct;
  for (const Point& p : s.cloud.points) distinct.insert({p.x(), p.y(), p.z()});
  EXPECT_EQ(distinct.size(), 600u) << "drawn without replacement";
  o.points = 4000;
  EXPECT_EQ(MakeTarget(cloud, o).cloud.size(), 1000u);
  o.sensor = true;
  try {
    MakeTarget(cloud, o);
    ADD_FAILURE() << "the sensor needs faces";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr);
  }
}

TEST(Degrade, VoxelGridKeepsOnePointPerCell) {
  const Points pts = {{0.001, 0.001, 0.001}, {0.002, 0.003, 0.004}, {0.011, 0, 0}, {-0.001, 0, 0}};
  const Points out = geometry::VoxelDownsample(pts, 0.01);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_NEAR(out[1].x(), 0.0015, 1e-12);  // the two points of cell (0,0,0) averaged
}

TEST(Degrade, DropoutRemovesAboutTheFraction) {
  Rng rng(3);
  const auto keep = DropoutKeep(100000, 0.3, rng);
  EXPECT_NEAR(double(keep.size()) / 100000.0, 0.7, 0.01);
}

TEST(Random, UniformRotationsAreProperAndSpreadOut) {
  Rng rng(1);
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Matrix3d R = rng.Rotation();
    ASSERT_NEAR(R.determinant(), 1.0, 1e-9);
    sum += R;
  }
  EXPECT_LT((sum / 20000.0).norm(), 0.03);  // E[R] = 0 for the uniform (Haar) distribution
}

}  // namespace
}  // namespace evorec::scene
