// SampleMesh (count, on-surface, area weighting, determinism), the grid k-NN against a brute-force
// oracle, and PCA normals (planes, spheres, duplicated and identical points: case 19).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "io/cloud_io.h"
#include "io/normals.h"
#include "core/random.h"
#include "io_test_util.h"

namespace evorec::io {
namespace {
using testing::Throws;

// Two disjoint triangles; the first has 3x the area of the second.
Mesh AreaRatioMesh() {
  Mesh m;
  m.vertices = {{0, 0, 0}, {3, 0, 0}, {0, 1, 0}, {10, 0, 1}, {11, 0, 1}, {10, 0, 2}};
  m.faces = {{0, 1, 2}, {3, 4, 5}};
  return m;
}

// Barycentric test: is p on triangle abc (within tol of its plane and inside it)?
bool OnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                const Eigen::Vector3d& c, double tol) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  if (std::abs(n.normalized().dot(p - a)) > tol) return false;
  const double area = n.norm();
  const double u = (c - b).cross(p - b).dot(n) / (area * area);
  const double v = (a - c).cross(p - c).dot(n) / (area * area);
  return u >= -tol && v >= -tol && u + v <= 1 + tol;
}

TEST(SampleMesh, CountOnSurfaceNormalsAndAreaWeighting) {
  const Mesh m = AreaRatioMesh();
  const size_t n = 40000;
  const Cloud c = SampleMesh(m, n, 42);
  ASSERT_EQ(c.size(), n);
  ASSERT_TRUE(c.has_normals());
  size_t in_big = 0;
  Eigen::Vector3d mean_big = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = c.points[i].cast<double>();
    const bool big = OnTriangle(p, m.vertices[0].cast<double>(), m.vertices[1].cast<double>(),
                                m.vertices[2].cast<double>(), 1e-6);
    const bool small = OnTriangle(p, m.vertices[3].cast<double>(), m.vertices[4].cast<double>(),
                                  m.vertices[5].cast<double>(), 1e-6);
    ASSERT_TRUE(big || small) << "sample " << i << " is off the mesh";
    // Face normals follow the winding: +z for the big triangle, -y for the small one.
    EXPECT_TRUE(c.normals[i].isApprox(big ? Point(0, 0, 1) : Point(0, -1, 0), 1e-6f));
    if (big) ++in_big, mean_big += p;
  }
  // Expected fraction 3/4; binomial sigma is 0.22 % at this n, tolerance 1 % (4.6 sigma).
  EXPECT_NEAR(double(in_big) / double(n), 0.75, 0.01);
  // Uniform inside the triangle: the samples' mean is its centroid (1, 1/3, 0).
  mean_big /= double(in_big);
  EXPECT_NEAR(mean_big.x(), 1.0, 0.02);
  EXPECT_NEAR(mean_big.y(), 1.0 / 3.0, 0.01);
}

TEST(SampleMesh, DeterministicForASeed) {
  const Mesh m = AreaRatioMesh();
  EXPECT_EQ(SampleMesh(m, 500, 7).points, SampleMesh(m, 500, 7).points);
  EXPECT_NE(SampleMesh(m, 500, 7).points, SampleMesh(m, 500, 8).points);
  // Fixed numbers: the generator and float derivation are ours, so every platform agrees.
  const Cloud c = SampleMesh(m, 1, 1);
  SplitMix64 rng(1);
  const double u = rng.Uniform();
  EXPECT_EQ(u < 0.75, c.points[0].z() == 0.f);
}

TEST(SampleMesh, DegenerateMeshIsUnusable) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  m.faces = {{0, 1, 2}};
  EXPECT_TRUE(Throws([&] { SampleMesh(m, 10, 1); }, ExitCode::kDataErr, "model unusable"));
  EXPECT_EQ(SampleMesh(m, 0, 1).size(), 0u);
}

std::vector<Point> RandomPoints(size_t n, uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<Point> pts;
  for (size_t i = 0; i < n; ++i)
    pts.emplace_back(float(rng.Uniform()), float(rng.Uniform() * 0.5), float(rng.Uniform() * 0.1));
  return pts;
}

TEST(NeighbourGrid, MatchesBruteForce) {
  for (size_t n : {1, 2, 17, 1000, 5000}) {
    std::vector<Point> pts = RandomPoints(n, n);
    if (n == 5000) pts[17] = Point(1e30f, 0, 0);  // a far outlier must not break the grid
    const NeighbourGrid grid(pts);
    std::vector<uint32_t> got;
    for (size_t q = 0; q < std::min<size_t>(n, 200); ++q) {
      if (n == 5000 && q == 17) continue;
      const size_t k = std::min<size_t>(n, 10);
      grid.KNearest(pts[q], k, &got);
      std::vector<float> brute;
      for (const Point& p : pts) brute.push_back((p - pts[q]).squaredNorm());
      std::sort(brute.begin(), brute.end());
      ASSERT_EQ(got.size(), k) << "n=" << n << " q=" << q;
      for (size_t j = 0; j < k; ++j)
        ASSERT_EQ((pts[got[j]] - pts[q]).squaredNorm(), brute[j]) << "n=" << n << " q=" << q << " j=" << j;
    }
  }
  const std::vector<Point> none;
  std::vector<uint32_t> got{1};
  NeighbourGrid(none).KNearest(Point(0, 0, 0), 4, &got);
  EXPECT_TRUE(got.empty());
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
  NormalStats s = EstimateNormals(plane, Eigen::Vector3d(0.25, 0.25, -1));
  EXPECT_EQ(s.degenerate, 0u);
  for (const Point& n : plane.normals) ASSERT_GT(n.z(), 0.999f);

  Cloud sphere;
  sphere.points = Sphere(4000, 3);
  s = EstimateNormals(sphere, Eigen::Vector3d::Zero());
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
  EstimateNormals(once, Eigen::Vector3d::Zero());
  const NormalStats s = EstimateNormals(twice, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.duplicates, 2000u);
  for (size_t i = 0; i < once.size(); ++i) {
    ASSERT_EQ(twice.normals[i], once.normals[i]);
    ASSERT_EQ(twice.normals[i + 2000], once.normals[i]);
  }
  // 10 000 identical points: quick, finite, flagged degenerate.
  Cloud same;
  same.points.assign(10000, Point(0.5f, 0.5f, 0.5f));
  const auto t0 = std::chrono::steady_clock::now();
  const NormalStats t = EstimateNormals(same, Eigen::Vector3d::Zero());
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
  const NormalStats l = EstimateNormals(line, Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(l.degenerate, 100u);
  for (const Point& n : line.normals) ASSERT_TRUE(n.allFinite());
}

}  // namespace
}  // namespace evorec::io
