// Preprocessing filters on synthetic clouds with known answers.
#include "detect/preprocess.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/random.h"

namespace evorec::detect {
namespace {

// A 1 m x 1 m table plane at z = 0 (5 mm grid) with a 10 cm cube of points floating above it.
Cloud TableWithCube(double offset = 0.0) {
  Cloud c;
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 200; ++j) c.points.emplace_back(0.005 * i + offset, 0.005 * j, 0.0);
  SplitMix64 rng(7);
  for (int k = 0; k < 3000; ++k) {
    Eigen::Vector3d p(rng.Uniform(), rng.Uniform(), rng.Uniform());
    p[k % 3] = (k / 3) % 2;  // on a face of the unit cube
    c.points.push_back((Eigen::Vector3d(0.4 + offset, 0.4, 0.05) + 0.1 * p).cast<float>());
  }
  return c;
}

TEST(Preprocess, PlaneRemovalKeepsTheObjectAndIsDeterministic) {
  Cloud a = TableWithCube(), b = TableWithCube();
  PlaneOptions opt;
  opt.threshold = 0.004;
  auto pa = RemoveDominantPlane(a, opt);
  auto pb = RemoveDominantPlane(b, opt);
  ASSERT_TRUE(pa && pb);
  EXPECT_NEAR(std::abs(pa->normal.z()), 1.0, 1e-6);
  EXPECT_NEAR(pa->d, 0.0, 1e-6);
  EXPECT_EQ(pa->inliers, 40000u);
  EXPECT_EQ(a.size(), 3000u);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a.points[i], b.points[i]);
}

TEST(Preprocess, PlaneRemovalFarFromTheOriginMatches) {
  Cloud near = TableWithCube(), far = TableWithCube(1e6);
  PlaneOptions opt;
  opt.threshold = 0.004;
  RemoveDominantPlane(near, opt);
  RemoveDominantPlane(far, opt);
  EXPECT_EQ(near.size(), far.size());
}

TEST(Preprocess, NoPlaneInARandomBlob) {
  Cloud c;
  SplitMix64 rng(3);
  for (int i = 0; i < 2000; ++i) c.points.emplace_back(rng.Uniform(), rng.Uniform(), rng.Uniform());
  PlaneOptions opt;
  opt.threshold = 0.001;
  EXPECT_FALSE(FindDominantPlane(c, opt).has_value());
}

TEST(Preprocess, DownsampleToCapsThePointCount) {
  Cloud c = TableWithCube();
  Cloud d = DownsampleTo(c, 5000);
  EXPECT_LE(d.size(), 5000u);
  EXPECT_GT(d.size(), 1000u);
}

TEST(Preprocess, CropBoxKeepsTheInside) {
  Cloud c = TableWithCube();
  Bounds box;
  box.min = {0.35, 0.35, 0.01};
  box.max = {0.55, 0.55, 0.5};
  CropBox(c, box);
  EXPECT_EQ(c.size(), 3000u);
}

TEST(Preprocess, StatisticalOutlierRemovalDropsIsolatedPoints) {
  Cloud c;
  SplitMix64 rng(5);
  for (int i = 0; i < 20000; ++i) c.points.emplace_back(rng.Uniform(), rng.Uniform(), 0.0);
  const size_t before = c.size();
  for (int i = 0; i < 20; ++i) c.points.emplace_back(0.1f * i, 2.0f + 0.3f * i, 1.0f);
  const size_t removed = StatisticalOutlierRemoval(c, 16, 3.0);
  EXPECT_GE(removed, 20u);
  EXPECT_LE(removed, 20u + before / 100);
  for (const auto& p : c.points) EXPECT_LT(p.y(), 1.5f);
}

TEST(Preprocess, ClustersSeparateTwoBlobs) {
  std::vector<Point> pts;
  for (int i = 0; i < 100; ++i) pts.emplace_back(0.001f * i, 0.0f, 0.0f);
  for (int i = 0; i < 50; ++i) pts.emplace_back(1.0f + 0.001f * i, 0.0f, 0.0f);
  pts.emplace_back(5.0f, 5.0f, 5.0f);
  auto clusters = EuclideanClusters(pts, 0.005, 10);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0].size(), 100u);
  EXPECT_EQ(clusters[1].size(), 50u);
}

// The detector's first round takes the scene stage's components (min_points 1) that have at
// least min_inliers points instead of clustering again: the same clusters in the same order,
// ties of size included.
TEST(Preprocess, ClustersWithAMinimumAreTheComponentsOfThatSize) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Point> pts;
  for (int blob = 0; blob < 40; ++blob) {  // blobs of 1 .. 40 points, some of equal size
    const Point c(3.0f * u(rng), 3.0f * u(rng), 3.0f * u(rng));
    const int n = 1 + blob % 20 + (blob % 3) * 10;
    for (int i = 0; i < n; ++i) pts.push_back(c + 0.01f * Point(u(rng), u(rng), u(rng)));
  }
  std::shuffle(pts.begin(), pts.end(), rng);
  const auto all = EuclideanClusters(pts, 0.02, 1);
  for (size_t min_points : {2u, 10u, 25u}) {
    std::vector<std::vector<int>> kept;
    for (const auto& c : all)
      if (c.size() >= min_points) kept.push_back(c);
    EXPECT_EQ(EuclideanClusters(pts, 0.02, min_points), kept) << min_points;
  }
}

// A cylinder (radius 5 cm, axis z) standing on a table, and a box face tangent to it: the crease
// at the table separates the side from the table, the curved side is one segment, and the
// tangent face (a smooth contact) joins it.
TEST(Preprocess, SmoothSegmentsSplitCreasesAndFollowCurvedSurfaces) {
  std::vector<Point> pts, normals;
  for (int i = 0; i < 60; ++i)  // table z = 0, x, y in [-0.15, 0.15)
    for (int j = 0; j < 60; ++j)
      pts.emplace_back(-0.15f + 0.005f * i, -0.15f + 0.005f * j, 0.0f),
          normals.emplace_back(0, 0, 1);
  const size_t table = pts.size();
  for (int a = 0; a < 120; ++a)  // the cylinder's side, up to 10 cm, 2.6 mm around
    for (int k = 1; k < 20; ++k) {
      const double t = 2 * M_PI * a / 120;
      pts.emplace_back(0.05 * std::cos(t), 0.05 * std::sin(t), 0.005 * k);
      normals.emplace_back(std::cos(t), std::sin(t), 0.0);
    }
  const size_t side = pts.size();
  for (int j = 0; j < 20; ++j)  // a box face x = 0.05, touching the cylinder at y = 0
    for (int k = 1; k < 20; ++k)
      pts.emplace_back(0.05f, -0.05f + 0.005f * j, 0.005f * k), normals.emplace_back(1, 0, 0);
  const std::vector<int> label = SmoothSegments(pts, normals, 0.008, 30.0);
  ASSERT_EQ(label.size(), pts.size());
  for (size_t i = 1; i < table; ++i) EXPECT_EQ(label[i], label[0]);
  for (size_t i = table + 1; i < side; ++i) ASSERT_EQ(label[i], label[table]) << i;
  EXPECT_NE(label[table], label[0]);
  for (size_t i = side; i < pts.size(); ++i) EXPECT_EQ(label[i], label[table]);
  EXPECT_EQ(SmoothSegments({}, {}, 0.01, 30.0).size(), 0u);
}

// An organized depth image (row-major, pinhole at the origin looking along +z, focal 570 px as
// the generator's depth camera): a plane at z = 1 m left of column 32, one at 1.2 m from it on,
// and flying pixels in column 32 at depths between the two (alternating, 0.1 m apart). With
// `noise`, axial Gaussian noise of 2 mm and 3 mm depth steps, as a structured-light camera's.
Cloud DepthImageWithEdge(bool flying, bool noise, size_t w = 64, size_t h = 48) {
  Cloud c;
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss(0.0, 0.002);
  for (size_t y = 0; y < h; ++y)
    for (size_t x = 0; x < w; ++x) {
      double z = x < 32 ? 1.0 : 1.2;
      if (flying && x == 32) z = y % 2 ? 1.05 : 1.15;
      if (noise) z = 0.003 * std::round((z + gauss(rng)) / 0.003);
      const Eigen::Vector3d ray((double(x) - 0.5 * w) / 570.0, (double(y) - 0.5 * h) / 570.0, 1.0);
      c.points.push_back((z * ray).cast<float>());
    }
  c.sensor_origin = Eigen::Vector3d::Zero();
  return c;
}

TEST(Preprocess, FlyingPixelsBetweenTheSidesOfADepthEdgeAreDroppedAndNoSurfacePoint) {
  for (bool noise : {false, true}) {
    Cloud c = DepthImageWithEdge(true, noise);
    const size_t dropped = DropFlyingPixels(c, 64, 48, Eigen::Vector3d::Zero(), 15.0);
    EXPECT_EQ(dropped, 48u) << "noise " << noise;  // the flying column, nothing else
    for (size_t y = 0; y < 48; ++y)
      for (size_t x = 0; x < 64; ++x)
        EXPECT_EQ(c.points[y * 64 + x].allFinite(), x != 32) << x << " " << y << " noise " << noise;
  }
  // A clean edge loses nothing: its two sides' edge pixels each have their surface beside them.
  Cloud clean = DepthImageWithEdge(false, true);
  EXPECT_EQ(DropFlyingPixels(clean, 64, 48, Eigen::Vector3d::Zero(), 15.0), 0u);
}

TEST(Preprocess, FlyingPixelFilterKeepsASteepSurfaceAndIgnoresUnorganizedClouds) {
  // A plane seen at 75 degrees incidence (depth rising 6.5 pixel spacings per column).
  Cloud steep;
  for (size_t y = 0; y < 40; ++y)
    for (size_t x = 0; x < 40; ++x) {
      const Eigen::Vector3d ray((double(x) - 20) / 570.0, (double(y) - 20) / 570.0, 1.0);
      const double z = 1.0 / (1.0 - std::tan(75 * M_PI / 180) * ray.x());
      steep.points.push_back((z * ray).cast<float>());
    }
  EXPECT_EQ(DropFlyingPixels(steep, 40, 40, Eigen::Vector3d::Zero(), 15.0), 0u);
  Cloud flying = DepthImageWithEdge(true, false);
  const Cloud before = flying;
  EXPECT_EQ(DropFlyingPixels(flying, 64, 47, Eigen::Vector3d::Zero(), 15.0), 0u);  // not w x h
  EXPECT_EQ(DropFlyingPixels(flying, 64, 48, Eigen::Vector3d::Zero(), 0.0), 0u);   // off
  EXPECT_EQ(flying.points, before.points);
}

TEST(Preprocess, DepthSmoothingFlattensNoiseAlongTheRaysWithoutMixingAnEdgesSides) {
  Cloud c = DepthImageWithEdge(false, true);
  const Cloud noisy = c;
  EXPECT_EQ(SmoothDepth(c, 64, 48, Eigen::Vector3d::Zero(), 2, 0.01), c.size());
  double before = 0, after = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    const size_t x = i % 64;
    const double truth = x < 32 ? 1.0 : 1.2;
    before += std::pow(noisy.points[i].z() - truth, 2);
    after += std::pow(c.points[i].z() - truth, 2);
    // Along its own ray: the direction from the sensor is unchanged.
    EXPECT_LT((c.points[i].normalized() - noisy.points[i].normalized()).norm(), 1e-6);
    // The edge's sides stay apart: no point pulled towards the other plane.
    EXPECT_LT(std::abs(c.points[i].z() - truth), 0.006) << x;
  }
  EXPECT_LT(std::sqrt(after / double(c.size())), 0.5 * std::sqrt(before / double(c.size())));
  Cloud unorganized = noisy;
  EXPECT_EQ(SmoothDepth(unorganized, 64, 47, Eigen::Vector3d::Zero(), 2, 0.01), 0u);
  EXPECT_EQ(unorganized.points, noisy.points);
}

}  // namespace
}  // namespace evorec::detect
