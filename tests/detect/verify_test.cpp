// Verification's visibility: points seen at grazing incidence are not expected.
#include "detect/verify.h"

#include <gtest/gtest.h>

#include <cmath>

namespace evorec::detect {
namespace {

// A 10 cm square patch (5 mm grid, normals +z) and the same patch as the scene.
Cloud Patch() {
  Cloud c;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
      c.points.emplace_back(0.005f * i, 0.005f * j, 0.0f), c.normals.emplace_back(0, 0, 1);
  return c;
}

TEST(Verify, GrazingPointsAreNotExpected) {
  const Cloud patch = Patch();
  const GridIndex grid(patch.points, 0.01);
  VerifyContext ctx;
  ctx.scene = &patch.points;
  ctx.grid = &grid;
  ctx.tau = 0.005;
  ctx.clutter_radius = 0;
  // The sensor 80 degrees off the patch's normal, 1 m away.
  const double a = 80.0 * M_PI / 180.0;
  ctx.viewpoint = Eigen::Vector3d(0.05 + std::sin(a), 0.05, std::cos(a));
  const Evidence all = Verify(patch, Pose(), ctx);
  EXPECT_EQ(all.visible, patch.size());
  EXPECT_EQ(all.inliers, patch.size());
  ctx.min_facing = std::cos(75.0 * M_PI / 180.0);
  const Evidence grazing = Verify(patch, Pose(), ctx);
  EXPECT_EQ(grazing.visible, 0u);
  EXPECT_EQ(grazing.score, 0.0);
  // Seen 60 degrees off the normal, every point is expected again.
  const double b = 60.0 * M_PI / 180.0;
  ctx.viewpoint = Eigen::Vector3d(0.05 + std::sin(b), 0.05, std::cos(b));
  EXPECT_EQ(Verify(patch, Pose(), ctx).visible, patch.size());
}

}  // namespace
}  // namespace evorec::detect
