// The normals estimator on the loader's cases (models without normals): a plane, a sphere,
// duplicated and identical points, collinear points and NaNs.
#include "geometry/normals.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "core/random.h"

namespace evorec::geometry {
namespace {

// The loader's call: 16 neighbours, away from the model's centroid.
NormalStats Estimate(Cloud& cloud, const Eigen::Vector3d& away_from) {
  NormalOptions o;
  o.away_from = away_from;
  return EstimateNormals(cloud, o);
}

std::vector<Point> Sphere(size_t n, uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<Point> pts;
  while (pts.size() < n) {
    const Eigen::Vector3d v(rng.Uniform() * 2 - 1, rng.Uniform() * 2 - 1, rng.Uniform() * 2 - 1);
    if (v.norm() > 0.1 && v.norm() <= 1) pts.push_back((v.normalized() * 0.2).cast<float>());
  }
  return pts;
}

TEST(Normals, PlaneAndSphere) {
  Cloud plane;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 50; ++j) plane.points.emplace_back(i * 0.01f, j * 0.01f, 0.f);
  NormalStats s = Estimate(plane, Eigen::Vector3d(0.25, 0.25, -1));
  EXPECT_EQ(s.degenerate, 0u);
  for (const Point& n : plane.normals) ASSERT_GT(n.z(), 0.999f);

  Cloud sphere;
  sphere.points = Sphere(4000, 3);
  s = Estimate(sphere, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.degenerate, 0u);
  size_t good = 0;
  for (size_t i = 0; i < sphere.size(); ++i) {
    ASSERT_NEAR(sphere.normals[i].norm(), 1.f, 1e-5f);
    if (sphere.normals[i].dot(sphere.points[i].normalized()) > 0.98f) ++good;
  }
  EXPECT_GT(double(good) / double(sphere.size()), 0.99);
}

TEST(Normals, Case19DuplicatesAndIdenticalPoints) {
  // Every point duplicated: same normals as the cloud without copies.
  Cloud once, twice;
  once.points = Sphere(2000, 5);
  twice.points = once.points;
  twice.points.insert(twice.points.end(), once.points.begin(), once.points.end());
  Estimate(once, Eigen::Vector3d::Zero());
  const NormalStats s = Estimate(twice, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.duplicates, 2000u);
  for (size_t i = 0; i < once.size(); ++i) {
    ASSERT_EQ(twice.normals[i], once.normals[i]);
    ASSERT_EQ(twice.normals[i + 2000], once.normals[i]);
  }
  // 10 000 identical points: quick, finite, flagged degenerate.
  Cloud same;
  same.points.assign(10000, Point(0.5f, 0.5f, 0.5f));
  const auto t0 = std::chrono::steady_clock::now();
  const NormalStats t = Estimate(same, Eigen::Vector3d::Zero());
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  EXPECT_EQ(t.duplicates, 9999u);
  EXPECT_EQ(t.degenerate, 1u);
  for (const Point& n : same.normals) {
    ASSERT_TRUE(n.allFinite());
    ASSERT_NEAR(n.norm(), 1.f, 1e-6f);
  }
  // Collinear points and NaNs: still finite unit normals.
  Cloud line;
  for (int i = 0; i < 100; ++i) line.points.emplace_back(i * 0.01f, 0.f, 0.f);
  line.points.emplace_back(std::nanf(""), 0.f, 0.f);
  const NormalStats l = Estimate(line, Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(l.degenerate, 100u);
  for (const Point& n : line.normals) ASSERT_TRUE(n.allFinite());
}

}  // namespace
}  // namespace evorec::geometry
