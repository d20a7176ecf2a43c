// RayTriangle against a plane intersection with barycentric coordinates, and its edge cases.
#include "geometry/ray_triangle.h"

#include <gtest/gtest.h>

#include <random>

namespace evorec::geometry {
namespace {

using V = Eigen::Vector3d;

TEST(RayTriangle, HitsTheInteriorAtItsDistance) {
  const V a(0, 0, 1), e1(1, 0, 0), e2(0, 1, 0);  // in the plane z = 1
  EXPECT_DOUBLE_EQ(RayTriangle(V(0.25, 0.25, 0), V(0, 0, 1), a, e1, e2), 1.0);
  const V dir = V(0.05, 0.05, 1).normalized();  // meets z = 1 at (0.25, 0.25)
  EXPECT_NEAR(RayTriangle(V(0.1, 0.1, -2), dir, a, e1, e2), 3.0 / dir.z(), 1e-12);
  // Behind the origin the distance is negative; the callers' near limits reject it.
  EXPECT_DOUBLE_EQ(RayTriangle(V(0.25, 0.25, 3), V(0, 0, 1), a, e1, e2), -2.0);
}

TEST(RayTriangle, MissesOutsideAndInThePlane) {
  const V a(0, 0, 1), e1(1, 0, 0), e2(0, 1, 0), up(0, 0, 1);
  EXPECT_EQ(RayTriangle(V(-0.1, 0.5, 0), up, a, e1, e2), -1.0);  // u < 0
  EXPECT_EQ(RayTriangle(V(0.5, -0.1, 0), up, a, e1, e2), -1.0);  // v < 0
  EXPECT_EQ(RayTriangle(V(0.6, 0.6, 0), up, a, e1, e2), -1.0);   // u + v > 1
  // A ray in the triangle's plane, and one within rounding of it.
  EXPECT_EQ(RayTriangle(V(-1, 0.2, 1), V(1, 0, 0), a, e1, e2), -1.0);
  EXPECT_EQ(RayTriangle(V(-1, 0.2, 1), V(1, 0, 1e-19).normalized(), a, e1, e2), -1.0);
}

TEST(RayTriangle, EdgesAndCornersCount) {
  const V a(0, 0, 0), e1(2, 0, 0), e2(0, 2, 0), down(0, 0, -1);
  EXPECT_DOUBLE_EQ(RayTriangle(V(0, 0, 1), down, a, e1, e2), 1.0);  // corner a
  EXPECT_DOUBLE_EQ(RayTriangle(V(1, 0, 1), down, a, e1, e2), 1.0);  // on e1
  EXPECT_DOUBLE_EQ(RayTriangle(V(1, 1, 1), down, a, e1, e2), 1.0);  // on the far edge
}

// Random triangles and rays: the same answer as intersecting the plane and reading the
// barycentric coordinates of the hit, away from the edges where either may round.
TEST(RayTriangle, AgreesWithPlaneAndBarycentricCoordinates) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1), w(-0.25, 1.0);
  const auto rnd = [&] { return V(u(rng), u(rng), u(rng)); };
  int hits = 0, misses = 0;
  for (int i = 0; i < 20000; ++i) {
    // Aimed at a random point of the triangle's plane around it: about a third are hits.
    const V a = rnd(), e1 = rnd(), e2 = rnd(), o = 3 * rnd();
    const V dir = (a + w(rng) * e1 + w(rng) * e2 - o).normalized();
    const V n = e1.cross(e2);
    const double denom = n.dot(dir);
    if (std::abs(denom) < 1e-3 * n.norm()) continue;  // near-grazing: ill-conditioned for both
    const double t = n.dot(a - o) / denom;
    const V p = o + t * dir - a;
    // p = b1 e1 + b2 e2, solved in the plane by least squares (exact for an in-plane p).
    Eigen::Matrix<double, 3, 2> E;
    E << e1, e2;
    const Eigen::Vector2d b = E.colPivHouseholderQr().solve(p);
    const double margin = std::min({b[0], b[1], 1 - b[0] - b[1]});
    if (std::abs(margin) < 1e-6) continue;
    const double got = RayTriangle(o, dir, a, e1, e2);
    if (margin > 0) {
      ++hits;
      EXPECT_NEAR(got, t, 1e-9 * (1 + std::abs(t))) << i;
    } else {
      ++misses;
      EXPECT_EQ(got, -1.0) << i;
    }
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(misses, 1000);
}

}  // namespace
}  // namespace evorec::geometry
