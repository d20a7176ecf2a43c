// The pile sensors on simple geometry: the laser's range noise, the depth camera's axial noise,
// quantisation, grazing-angle losses and flying pixels.
#include "scene/scanner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace evorec::scene {
namespace {

// A square of side 2 * half in the plane z = height, owner 0.
RayCaster Floor(double half, double height = 0.0) {
  RayCaster rc;
  rc.Add(
      {{-half, -half, height}, {half, -half, height}, {half, half, height}, {-half, half, height}},
      {{0, 1, 2}, {0, 2, 3}}, 0);
  rc.Build();
  return rc;
}

struct Stats {
  double mean = 0, sd = 0;
  size_t n = 0;
};

Stats ZStats(const Cloud& c, double height) {
  Stats s;
  double sum = 0, sum2 = 0;
  for (const Point& p : c.points) {
    if (!p.allFinite()) continue;
    const double d = p.z() - height;
    sum += d, sum2 += d * d, ++s.n;
  }
  s.mean = sum / double(s.n);
  s.sd = std::sqrt(sum2 / double(s.n) - s.mean * s.mean);
  return s;
}

TEST(Scanner, LaserRangeNoiseIsATenthToHalfAMillimetre) {
  const RayCaster rc = Floor(0.3);
  Viewpoint v{{0, -0.01, 0.7}, {0, 0, 0}};
  LaserParams p;
  p.fov_h_deg = p.fov_v_deg = 10;
  Rng rng(1);
  const Scan s = ScanLaser(rc, v, p, rng);
  const Stats z = ZStats(s.cloud, 0.0);
  ASSERT_GT(z.n, 2000u);
  EXPECT_GT(z.sd, 0.0001);
  EXPECT_LT(z.sd, 0.0005);
  EXPECT_LT(std::abs(z.mean), 0.00003);
  EXPECT_EQ(s.points[0], z.n);
  EXPECT_EQ(s.visible_rays[0], s.unoccluded_rays[0]);
}

TEST(Scanner, LaserLosesReturnsAtGrazingAngles) {
  const RayCaster rc = Floor(3.0);
  LaserParams p;
  p.fov_h_deg = p.fov_v_deg = 6;
  Rng rng(2);
  // Looking down at 90 degrees: every ray returns; at 7 degrees above the floor (83 degrees
  // incidence) most do not.
  const Scan steep = ScanLaser(rc, Viewpoint{{0, 0, 0.7}, {0, 0.001, 0}}, p, rng);
  const Scan grazing = ScanLaser(rc, Viewpoint{{0, -1.0, 0.123}, {0, 0, 0}}, p, rng);
  EXPECT_EQ(steep.points[0], steep.visible_rays[0]);
  ASSERT_GT(grazing.visible_rays[0], 1000u);
  EXPECT_LT(double(grazing.points[0]), 0.3 * double(grazing.visible_rays[0]));
}

TEST(Scanner, DepthCameraNoiseGrowsWithDepthAndIsQuantised) {
  DepthCameraParams p;
  p.width = 160, p.height = 120;  // the full camera's focal length: its quantisation
  Stats near, far;
  for (double depth : {0.8, 2.0}) {
    const RayCaster rc = Floor(5.0);
    Rng rng(3);
    const Scan s = ScanDepthCamera(rc, Viewpoint{{0, 0, depth}, {0, 0, 0}}, p, rng);
    ASSERT_EQ(s.cloud.size(), size_t(p.width * p.height));
    std::set<long> levels;
    for (const Point& q : s.cloud.points) {
      ASSERT_TRUE(q.allFinite());
      const double z = depth - q.z();  // depth along the optical axis (straight down)
      EXPECT_NEAR(QuantizeDepth(p, z), z, 2e-6);
      levels.insert(std::lround(z * 1e5));
    }
    EXPECT_LT(levels.size(), 30u);  // a few disparity steps, not a continuum
    const Stats st = ZStats(s.cloud, 0.0);
    (depth < 1 ? near : far) = st;
    const double step = depth * depth / (p.baseline * p.fx) * p.disparity_step;
    const double expect = std::sqrt(std::pow(AxialSigma(p, depth), 2) + step * step / 12);
    EXPECT_GT(st.sd, 0.6 * expect) << depth;
    EXPECT_LT(st.sd, 1.6 * expect) << depth;
  }
  EXPECT_GT(far.sd, 2 * near.sd);
}

// A box in front of the floor: depth edges give points between the two surfaces (flying
// pixels), none when their probability is 0; the box's projector shadow is missing.
TEST(Scanner, DepthCameraFlyingPixelsAndShadows) {
  RayCaster rc;
  rc.Add({{-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, 2, 0}}, {{0, 1, 2}, {0, 2, 3}}, 0);
  rc.Add({{-0.1, -0.1, 0.3}, {0.1, -0.1, 0.3}, {0.1, 0.1, 0.3}, {-0.1, 0.1, 0.3}},
         {{0, 1, 2}, {0, 2, 3}}, 1);
  rc.Build();
  const Viewpoint v{{0, 0, 1.0}, {0, 0, 0}};
  for (double probability : {0.5, 0.0}) {
    DepthCameraParams p;
    p.flying_probability = probability;
    Rng rng(4);
    const Scan s = ScanDepthCamera(rc, v, p, rng);
    size_t between = 0, missing = 0;
    for (const Point& q : s.cloud.points) {
      if (!q.allFinite()) {
        ++missing;
        continue;
      }
      between += q.z() > 0.03 && q.z() < 0.27 ? 1 : 0;
    }
    if (probability > 0) {
      EXPECT_GT(between, 100u);
    } else {
      EXPECT_EQ(between, 0u);
    }
    EXPECT_GT(missing, 500u);  // the projector's shadow of the box on the floor
  }
}

}  // namespace
}  // namespace evorec::scene
