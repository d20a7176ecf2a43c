// The rasterizer against geometry: planes at known depths, a cube's silhouette area, depth
// against a brute-force ray caster (geometry::RayTriangle), near-plane clipping, point splats.
#include "render/raster.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "geometry/ray_triangle.h"

namespace evorec::render {
namespace {

// An axis-aligned cube of side `side` centred on the model origin, 12 outward triangles.
Mesh RasterCube(double side) {
  Mesh m;
  const float h = float(side / 2);
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h);
  const uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.push_back({q[0], q[1], q[2]});
    m.faces.push_back({q[0], q[2], q[3]});
  }
  return m;
}

// A square in the model's z = 0 plane, half-width h.
Mesh RasterSquare(float h) {
  Mesh m;
  m.vertices = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

Intrinsics Kinect() { return {572.4, 573.6, 325.3, 242.0, 640, 480}; }

size_t Covered(const DepthImage& d) {
  size_t n = 0;
  for (float z : d.depth) n += z > 0;
  return n;
}

TEST(RenderDepth, APlaneFacingTheCameraRendersItsDepth) {
  const Pose pose = Pose::FromAxisAngle(Eigen::Vector3d::Zero(), {0, 0, 0.8});
  const DepthImage d = RenderDepth(RasterSquare(5.0f), pose, Kinect());
  ASSERT_EQ(d.width, 640);
  ASSERT_EQ(d.height, 480);
  for (float z : d.depth) ASSERT_NEAR(z, 0.8, 1e-6);
}

TEST(RenderDepth, ATiltedPlaneMatchesTheRayCaster) {
  // Perspective-correct depth: a plane tilted by 50 degrees, every pixel against its ray.
  const Mesh square = RasterSquare(0.3f);
  const Pose pose = Pose::FromAxisAngle({0.0, 50.0 * M_PI / 180.0, 0.0}, {0.02, -0.01, 0.7});
  const Intrinsics K = Kinect();
  const DepthImage d = RenderDepth(square, pose, K);
  size_t both = 0, disagree = 0;
  for (int row = 0; row < K.height; ++row) {
    for (int col = 0; col < K.width; ++col) {
      const Eigen::Vector3d dir =
          Eigen::Vector3d((col - K.cx) / K.fx, (row - K.cy) / K.fy, 1).normalized();
      double best = -1;
      for (const auto& f : square.faces) {
        const Eigen::Vector3d a = pose * square.vertices[f[0]].cast<double>();
        const Eigen::Vector3d b = pose * square.vertices[f[1]].cast<double>();
        const Eigen::Vector3d c = pose * square.vertices[f[2]].cast<double>();
        const double t = geometry::RayTriangle(Eigen::Vector3d::Zero(), dir, a, b - a, c - a);
        if (t > 0 && (best < 0 || t < best)) best = t;
      }
      const float z = d.at(col, row);
      if (best > 0 && z > 0) {
        ++both;
        EXPECT_NEAR(z, best * dir.z(), 2e-6) << col << " " << row;
      } else if ((best > 0) != (z > 0)) {
        ++disagree;  // only where the pixel centre lies on the silhouette's edge
      }
    }
  }
  EXPECT_GT(both, 20000u);
  EXPECT_LT(disagree, 20u);
}

TEST(RenderDepth, ACubesSilhouetteHasItsProjectedArea) {
  // A 0.1 m cube 0.6 m away, face-on: the front face (at 0.55 m) is the silhouette.
  const Intrinsics K = Kinect();
  const DepthImage d = RenderDepth(RasterCube(0.1), Pose::FromAxisAngle({0, 0, 0}, {0, 0, 0.6}), K);
  const double w = K.fx * 0.1 / 0.55, h = K.fy * 0.1 / 0.55;
  EXPECT_NEAR(double(Covered(d)), w * h, w + h);  // within half a pixel along the border
  const int cu = int(std::lround(K.cx)), cv = int(std::lround(K.cy));
  EXPECT_NEAR(d.at(cu, cv), 0.55, 1e-6);
  EXPECT_EQ(d.at(0, 0), 0.0f);
  // Turned 45 degrees about the vertical: two faces, sqrt(2) wider, still ~h tall at the edge.
  const DepthImage turned =
      RenderDepth(RasterCube(0.1), Pose::FromAxisAngle({0, M_PI / 4, 0}, {0, 0, 0.6}), K);
  // Beside the front edge (z0) the faces recede at 45 degrees: z = z0 + |x| along the ray x = a z.
  const double z0 = 0.6 - 0.05 * std::sqrt(2.0), a = std::abs((cu - K.cx) / K.fx);
  EXPECT_NEAR(turned.at(cu, cv), z0 / (1 - a), 1e-6);
  EXPECT_GT(Covered(turned), Covered(d));
}

TEST(Rasterizer, OrthographicCubeIsItsSideSquared) {
  Camera camera;
  camera.projection = Projection::kOrthographic;
  camera.K = {1000, 1000, 99.5, 99.5, 200, 200};  // 1000 px per metre
  camera.world_to_camera = Pose::FromAxisAngle({0, 0, 0}, {0, 0, 1});
  Frame frame(200, 200, Rgb{});
  DrawMesh(camera, RasterCube(0.1), Pose::Identity(), DrawStyle{}, &frame);
  size_t covered = 0;
  for (int id : frame.id) covered += id == 0;
  EXPECT_NEAR(double(covered), 100.0 * 100.0, 2 * 100.0);
  EXPECT_NEAR(frame.depth[100 * 200 + 100], 0.95, 1e-6);
}

TEST(Rasterizer, TrianglesThroughTheNearPlaneAreClipped) {
  // A floor plane running from behind the camera to far ahead: no crash, the lower half of the
  // image covered, depth growing towards the horizon.
  Mesh floor;
  floor.vertices = {{-5, 0.5f, -5}, {5, 0.5f, -5}, {5, 0.5f, 50}, {-5, 0.5f, 50}};
  floor.faces = {{0, 1, 2}, {0, 2, 3}};
  const Intrinsics K = Kinect();
  const DepthImage d = RenderDepth(floor, Pose::Identity(), K);
  const float lower = d.at(320, 470), mid = d.at(320, 300);
  EXPECT_NEAR(lower, 0.5 * K.fy / (470 - K.cy), 1e-4);
  EXPECT_NEAR(mid, 0.5 * K.fy / (300 - K.cy), 1e-4);
  EXPECT_EQ(d.at(320, 100), 0.0f);  // above the horizon
}

TEST(Rasterizer, NearerSurfacesWinAndOverlaysWinWithinTheirBias) {
  Camera camera;
  camera.K = Kinect();
  Frame frame(640, 480, Rgb{});
  DrawStyle back;
  back.id = 1;
  DrawMesh(camera, RasterSquare(1.0f), Pose::FromAxisAngle({0, 0, 0}, {0, 0, 1.0}), back, &frame);
  DrawStyle front;
  front.id = 2;
  DrawMesh(camera, RasterSquare(0.1f), Pose::FromAxisAngle({0, 0, 0}, {0, 0, 0.9}), front, &frame);
  const size_t centre = 242 * 640 + 325;
  EXPECT_EQ(frame.id[centre], 2);
  // Points 2 mm behind the big square: hidden without a bias, drawn with a 5 mm one.
  const std::vector<Point> points = {{0.2f, 0.2f, 1.002f}};
  DrawStyle overlay;
  overlay.id = 3;
  const SplatStyle splat{0.0, 2, 2};
  DrawPoints(camera, points, Eigen::Vector3d::Zero(), {}, splat, overlay, &frame);
  const Eigen::Vector3d uvz = ProjectCamera(camera, {0.2, 0.2, 1.002});
  const size_t at = size_t(std::lround(uvz.y())) * 640 + size_t(std::lround(uvz.x()));
  EXPECT_EQ(frame.id[at], 1);
  overlay.depth_bias = 0.005;
  DrawPoints(camera, points, Eigen::Vector3d::Zero(), {}, splat, overlay, &frame);
  EXPECT_EQ(frame.id[at], 3);
  EXPECT_EQ(frame.id[at + 2], 3);  // a 5 x 5 splat
  EXPECT_EQ(frame.id[at + 3], 1);
}

TEST(Rasterizer, LookAtCentresTheTargetWithUpUp) {
  Camera camera;
  camera.K = Kinect();
  camera.world_to_camera = LookAt({1, 1, 1}, {0, 0, 0}, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d centre =
      ProjectCamera(camera, camera.world_to_camera * Eigen::Vector3d::Zero());
  EXPECT_NEAR(centre.x(), camera.K.cx, 1e-9);
  EXPECT_NEAR(centre.y(), camera.K.cy, 1e-9);
  const Eigen::Vector3d above =
      ProjectCamera(camera, camera.world_to_camera * Eigen::Vector3d(0, 0, 0.1));
  EXPECT_LT(above.y(), centre.y() - 1.0);
  EXPECT_NEAR(above.x(), centre.x(), 1e-9);
  EXPECT_EQ(DefaultUp(Eigen::Vector3d::UnitZ()), -Eigen::Vector3d::UnitY());
  EXPECT_EQ(DefaultUp(Eigen::Vector3d(1, 0, -0.5).normalized()), Eigen::Vector3d::UnitZ());
}

TEST(Rasterizer, ImageSizesOutOfRangeAreUsageErrors) {
  Intrinsics K = Kinect();
  K.width = 0;
  EXPECT_THROW(RenderDepth(RasterCube(0.1), Pose::Identity(), K), Error);
  K.width = 1 << 20;
  try {
    RenderDepth(RasterCube(0.1), Pose::Identity(), K);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
    EXPECT_NE(std::string(e.what()).find("width"), std::string::npos);
  }
}

}  // namespace
}  // namespace evorec::render
