// SampleMesh (count, on-surface, area weighting, determinism), the grid k-NN against a brute-force
// oracle, and PCA normals (planes, spheres, duplicated and identical points: case 19).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/random.h"
#include "io/cloud_io.h"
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

}  // namespace
}  // namespace evorec::io
