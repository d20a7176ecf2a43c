// Verification's visibility: points seen at grazing incidence are not expected.
#include "detect/verify.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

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

namespace evorec::detect {
namespace {

// Points on the faces of an axis-aligned box [lo, hi] on a `step` grid, outward normals.
Cloud BoxSurface(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double step) {
  Cloud c;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int nu = int(std::round((hi[u] - lo[u]) / step)),
                nv = int(std::round((hi[v] - lo[v]) / step));
      for (int i = 0; i <= nu; ++i)
        for (int j = 0; j <= nv; ++j) {
          Eigen::Vector3d p;
          p[axis] = side ? hi[axis] : lo[axis];
          p[u] = lo[u] + (hi[u] - lo[u]) * i / nu;
          p[v] = lo[v] + (hi[v] - lo[v]) * j / nv;
          Eigen::Vector3d n = Eigen::Vector3d::Zero();
          n[axis] = side ? 1 : -1;
          c.points.push_back(p.cast<float>());
          c.normals.push_back(n.cast<float>());
        }
    }
  return c;
}

// Scene points of the z = 0 plane on a 4 mm grid over [-r, r]^2 outside the rectangle `hole`
// (x, y half sizes), normals +z (towards a sensor above).
void AddPlane(Cloud& scene, double r, const Eigen::Vector2d& hole) {
  for (double x = -r; x <= r + 1e-9; x += 0.004)
    for (double y = -r; y <= r + 1e-9; y += 0.004) {
      if (std::abs(x) < hole.x() && std::abs(y) < hole.y()) continue;
      scene.points.emplace_back(float(x), float(y), 0.0f);
      scene.normals.emplace_back(0, 0, 1);
    }
}

struct PlaneScene {
  Cloud scene;
  std::optional<GridIndex> grid;
  VerifyContext ctx;
  // radius 0: the tangent-plane continuation rule
  void Finish(bool continuation, double radius = 0.03) {
    grid.emplace(scene.points, 0.01);
    ctx = VerifyContext();
    ctx.scene = &scene.points;
    ctx.grid = &*grid;
    ctx.viewpoint = Eigen::Vector3d(0, 0, 1);
    ctx.tau = 0.01;
    ctx.clutter_radius = 0.025;
    ctx.min_facing = std::cos(85.0 * M_PI / 180.0);
    if (continuation) {
      ctx.normals = &scene.normals;
      ctx.continuation_cos = std::cos(45.0 * M_PI / 180.0);
      ctx.continuation_tol = 0.01;
      ctx.continuation_radius = radius;  // 3 tau: the curved rule
      ctx.continuation_step = 0.01;
      ctx.continuation_step_tol = 0.0025;
      ctx.veil_cos = std::cos(75.0 * M_PI / 180.0);
    }
  }
};

// A small box (8 x 6 x 5 cm) posed with its top face on a larger box's face: the face runs on
// past the small box's outline, which is the misfit the clutter term must see.
void SmallBoxOnALargeFaceIsClutter(double radius) {
  const Cloud box = BoxSurface({-0.04, -0.03, -0.05}, {0.04, 0.03, 0.0}, 0.005);
  const Cloud shell = BoxSurface({-0.04, -0.03, -0.05}, {0.04, 0.03, 0.0}, 0.01);
  PlaneScene s;
  AddPlane(s.scene, 0.15, {0, 0});
  s.Finish(true, radius);
  const Evidence e = Verify(box, Pose(), s.ctx, &shell);
  EXPECT_GT(e.inlier_fraction, 0.95);
  EXPECT_GT(e.clutter_fraction, 0.3);  // max_clutter_fraction is 0.12
}
TEST(Verify, SmallBoxOnALargeFaceIsClutter) {
  for (double radius : {0.0, 0.03}) {  // the tangent-plane rule and the curved one
    SCOPED_TRACE(radius);
    SmallBoxOnALargeFaceIsClutter(radius);
  }
}

// The same box resting on the face (bottom at z = 0), seen from above: the face around it and
// flying pixels between its top edge and the face (the depth camera's mixed pixels) are
// unexplained points near the model, but neither continues the box's own surface.
void TouchingSupportAndFlyingPixelsAreNotClutter(double radius) {
  const Cloud box = BoxSurface({-0.04, -0.03, 0.0}, {0.04, 0.03, 0.05}, 0.005);
  const Cloud shell = BoxSurface({-0.04, -0.03, 0.0}, {0.04, 0.03, 0.05}, 0.01);
  PlaneScene s;
  // What the sensor sees: the top face and the support around the box's footprint.
  for (size_t i = 0; i < box.size(); ++i)
    if (box.normals[i].z() > 0.5)
      s.scene.points.push_back(box.points[i]), s.scene.normals.emplace_back(0, 0, 1);
  AddPlane(s.scene, 0.15, {0.04, 0.03});
  // Flying pixels: a veil 1.5 cm outside the long sides, at heights between the two surfaces,
  // their normals across the ray (as a veil's are).
  for (double x = -0.04; x <= 0.04; x += 0.004)
    for (double z = 0.005; z < 0.05; z += 0.005)
      for (double side : {-1.0, 1.0}) {
        s.scene.points.emplace_back(float(x), float(side * 0.045), float(z));
        s.scene.normals.emplace_back(0.0f, float(side), 0.0f);
      }
  s.Finish(false);
  const Evidence plain = Verify(box, Pose(), s.ctx, &shell);
  EXPECT_GT(plain.clutter_fraction, 0.12);  // every unexplained nearby point: rejected
  s.Finish(true, radius);
  const Evidence e = Verify(box, Pose(), s.ctx, &shell);
  EXPECT_GT(e.inlier_fraction, 0.95);
  EXPECT_LT(e.clutter_fraction, 0.02);
}
TEST(Verify, TouchingSupportAndFlyingPixelsAreNotClutter) {
  for (double radius : {0.0, 0.03}) {  // the tangent-plane rule and the curved one
    SCOPED_TRACE(radius);
    TouchingSupportAndFlyingPixelsAreNotClutter(radius);
  }
}

}  // namespace
}  // namespace evorec::detect

namespace evorec::detect {
namespace {

// An 8 x 6 cm patch of the z = 0 plane on a 5 mm grid (normals +z): a box face lying in it.
Cloud FlatPatch() {
  Cloud c;
  for (double x = -0.04; x <= 0.04 + 1e-9; x += 0.005)
    for (double y = -0.03; y <= 0.03 + 1e-9; y += 0.005)
      c.points.emplace_back(float(x), float(y), 0.0f), c.normals.emplace_back(0, 0, 1);
  return c;
}

// The sensor `deg` degrees off the plane's normal, 1 m from the patch.
Eigen::Vector3d ViewAt(double deg) {
  const double a = deg * M_PI / 180.0;
  return {std::sin(a), 0.0, std::cos(a)};
}

// A patch lying in a far floor seen at grazing incidence (80 degrees, beyond veil_incidence
// 75): the floor runs on past the patch's outline. Every floor point is seen edge-on, as the
// patch's own explained points are, so they are clutter (the Kinect milk scene's false cartons
// on the far floor); seen at 30 degrees the same floor is clutter too.
void EdgeOnSurfaceRunningOnPastTheModelIsClutter(double radius) {
  const Cloud patch = FlatPatch();
  for (double deg : {80.0, 30.0}) {
    SCOPED_TRACE(deg);
    PlaneScene s;
    AddPlane(s.scene, 0.15, {0, 0});
    s.Finish(true, radius);
    s.ctx.viewpoint = ViewAt(deg);
    const Evidence e = Verify(patch, Pose(), s.ctx, &patch);
    EXPECT_GT(e.inlier_fraction, 0.95);
    EXPECT_GT(e.clutter_fraction, 0.3);
  }
}
TEST(Verify, EdgeOnSurfaceRunningOnPastTheModelIsClutter) {
  for (double radius : {0.0, 0.03}) {  // the tangent-plane rule and the curved one
    SCOPED_TRACE(radius);
    EdgeOnSurfaceRunningOnPastTheModelIsClutter(radius);
  }
}

// Beside a surface seen properly (60 degrees), points seen edge-on stay out of the clutter even
// where they continue it smoothly (flying pixels).
void EdgeOnPointsBesideASurfaceSeenProperlyAreNotClutter(double radius) {
  const Cloud patch = FlatPatch();
  PlaneScene s;
  s.scene = patch;
  // A ring 5-25 mm outside the patch, normals tilted 20 degrees away from the sensor's side:
  // 80 degrees from their rays, 20 from the patch's normal.
  const Eigen::Vector3d tilted(-std::sin(20 * M_PI / 180), 0, std::cos(20 * M_PI / 180));
  for (double x = -0.065; x <= 0.065 + 1e-9; x += 0.005)
    for (double y = -0.055; y <= 0.055 + 1e-9; y += 0.005) {
      if (std::abs(x) < 0.045 && std::abs(y) < 0.035) continue;
      s.scene.points.emplace_back(float(x), float(y), 0.0f);
      s.scene.normals.push_back(tilted.cast<float>());
    }
  s.Finish(true, radius);
  s.ctx.viewpoint = ViewAt(60);
  const Evidence e = Verify(patch, Pose(), s.ctx, &patch);
  EXPECT_GT(e.inlier_fraction, 0.95);
  EXPECT_LT(e.clutter_fraction, 0.02);
  s.ctx.veil_cos = 0;  // without the veil rule they continue the patch's surface
  EXPECT_GT(Verify(patch, Pose(), s.ctx, &patch).clutter_fraction, 0.3);
}
TEST(Verify, EdgeOnPointsBesideASurfaceSeenProperlyAreNotClutter) {
  for (double radius : {0.0, 0.03}) {  // the tangent-plane rule and the curved one
    SCOPED_TRACE(radius);
    EdgeOnPointsBesideASurfaceSeenProperlyAreNotClutter(radius);
  }
}

// The removed support plane is observed surface. A patch 8 mm above it, parallel, explaining
// what the plane removal left of a noisy plane (its points scatter by 5 mm: a depth camera's
// far table), has the plane around it as clutter. The same patch above a plane whose points
// scatter by 1 mm is a low face of its own (a burner's base ring, a book lying flat), and a box
// standing on the plane meets it at a crease: neither has the plane as clutter.
void SupportPlaneRunningOnPastTheModelIsClutter(double radius) {
  auto support_plane = [](double scatter) {
    Cloud plane;
    AddPlane(plane, 0.15, {0, 0});
    for (size_t i = 0; i < plane.size(); ++i)
      plane.points[i].z() = float(i % 2 ? scatter : -scatter);
    return plane;
  };
  Cloud patch = FlatPatch();
  for (Point& p : patch.points) p.z() = 0.008f;
  for (double scatter : {0.005, 0.001}) {
    SCOPED_TRACE(scatter);
    const Cloud support = support_plane(scatter);
    const GridIndex support_grid(support.points, 0.01);
    PlaneScene s;
    s.scene = patch;  // what the plane removal kept
    s.Finish(true, radius);
    EXPECT_LT(Verify(patch, Pose(), s.ctx, &patch).clutter_fraction, 0.02);
    s.ctx.support = &support_grid;
    s.ctx.support_points = &support.points;
    s.ctx.support_normal = Eigen::Vector3d::UnitZ();
    const Evidence e = Verify(patch, Pose(), s.ctx, &patch);
    EXPECT_GT(e.inlier_fraction, 0.95);
    if (scatter > 0.004)
      EXPECT_GT(e.clutter_fraction, 0.3);
    else
      EXPECT_LT(e.clutter_fraction, 0.02);
  }
  const Cloud support = support_plane(0.005);
  const GridIndex support_grid(support.points, 0.01);
  const Cloud box = BoxSurface({-0.04, -0.03, 0.0}, {0.04, 0.03, 0.05}, 0.005);
  const Cloud shell = BoxSurface({-0.04, -0.03, 0.0}, {0.04, 0.03, 0.05}, 0.01);
  PlaneScene s;
  const Eigen::Vector3d view(0.6, 0.3, 0.8);  // sees the top and two sides
  for (size_t i = 0; i < box.size(); ++i)
    if (box.normals[i].cast<double>().dot(view) > 0.1 && box.points[i].z() > 0.008f)
      s.scene.points.push_back(box.points[i]), s.scene.normals.push_back(box.normals[i]);
  s.Finish(true, radius);
  s.ctx.viewpoint = view;
  s.ctx.support = &support_grid;
  s.ctx.support_points = &support.points;
  s.ctx.support_normal = Eigen::Vector3d::UnitZ();
  const Evidence e = Verify(box, Pose(), s.ctx, &shell);
  EXPECT_GT(e.inlier_fraction, 0.9);
  EXPECT_LT(e.clutter_fraction, 0.02);
}
TEST(Verify, SupportPlaneRunningOnPastTheModelIsClutter) {
  for (double radius : {0.0, 0.03}) {  // the tangent-plane rule and the curved one
    SCOPED_TRACE(radius);
    SupportPlaneRunningOnPastTheModelIsClutter(radius);
  }
}

}  // namespace
}  // namespace evorec::detect

namespace evorec::detect {
namespace {

// The upper half of a sphere of radius r centred at `c` (normals outward: towards a sensor
// above), about `step` apart along meridians and parallels.
void AddSphere(Cloud& scene, const Eigen::Vector3d& c, double r, double step) {
  for (double polar = 0; polar <= M_PI / 2 + 1e-9; polar += step / r) {
    const int n = std::max(1, int(std::round(2 * M_PI * r * std::sin(polar) / step)));
    for (int i = 0; i < n; ++i) {
      const double az = 2 * M_PI * i / n;
      const Eigen::Vector3d u(std::sin(polar) * std::cos(az), std::sin(polar) * std::sin(az),
                              std::cos(polar));
      scene.points.push_back((c + r * u).cast<float>());
      scene.normals.push_back(u.cast<float>());
    }
  }
}

// A 4 cm cube sunk into a 5 cm sphere, its top face tangent to the sphere's top, seen from
// above (a small box explaining part of a larger curved object): the sphere's surface runs on
// smoothly past the cube's outline, curving away from its top face by more than tau and turning
// its normals by more than 45 degrees within the clutter radius. The tangent planes of the
// surface the top face explains hold little of it; the curved rule counts it as clutter, as
// the rest of a flat face around a box is.
TEST(Verify, CurvedSurfaceRunningOnPastASmallModelIsClutter) {
  const Cloud cube = BoxSurface({-0.02, -0.02, -0.04}, {0.02, 0.02, 0.0}, 0.005);
  const Cloud shell = BoxSurface({-0.02, -0.02, -0.04}, {0.02, 0.02, 0.0}, 0.01);
  PlaneScene s;
  AddSphere(s.scene, {0, 0, -0.05}, 0.05, 0.004);
  s.Finish(true);
  const Evidence e = Verify(cube, Pose(), s.ctx, &shell);
  EXPECT_GT(e.inliers, 25u);
  EXPECT_GT(e.clutter_fraction, 0.3);
  s.Finish(true, 0);
  const Evidence planar = Verify(cube, Pose(), s.ctx, &shell);
  EXPECT_LT(planar.clutter_fraction, 0.5 * e.clutter_fraction);
}

// The sphere itself at its true pose, with a box standing beside it whose top face, 2 cm up,
// reaches to within a few millimetres of the sphere's side: the box's face meets the sphere at
// a crease (its normal 60 degrees and more from the sphere's there), so it is a touching
// neighbour, not clutter; without the continuation rule every unexplained point near the
// sphere counts.
TEST(Verify, NeighbourTouchingACurvedSurfaceIsNotClutter) {
  Cloud sphere;
  AddSphere(sphere, {0, 0, 0}, 0.05, 0.004);
  PlaneScene s;
  s.scene = sphere;
  for (double x = 0.048; x <= 0.12; x += 0.004)
    for (double y = -0.08; y <= 0.08 + 1e-9; y += 0.004)
      s.scene.points.emplace_back(float(x), float(y), 0.02f), s.scene.normals.emplace_back(0, 0, 1);
  s.Finish(false);
  const Evidence plain = Verify(sphere, Pose(), s.ctx, &sphere);
  EXPECT_GT(plain.clutter, 80);  // the box's face within the clutter radius
  s.Finish(true);
  const Evidence e = Verify(sphere, Pose(), s.ctx, &sphere);
  EXPECT_GT(e.inlier_fraction, 0.95);
  EXPECT_LT(e.clutter, 0.05 * plain.clutter);
}

}  // namespace
}  // namespace evorec::detect
