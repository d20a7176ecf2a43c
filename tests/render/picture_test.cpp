// Pictures of results: the fitted camera frames the scan, the viewpoint rule (sensor, the
// frame's origin, an oblique view), overlays drawn where they are, labels through FreeType.
#include "render/picture.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "render/text.h"

namespace evorec::render {
namespace {

// A 0.4 m square patch of the plane z = depth, `n` x `n` points, seen from the origin.
Cloud PicturePlane(double depth, int n = 60) {
  Cloud c;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      c.points.emplace_back(float(-0.2 + 0.4 * i / (n - 1)), float(-0.2 + 0.4 * j / (n - 1)),
                            float(depth));
  return c;
}

Mesh PictureCube(float h) {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h);
  const uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                            {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m.faces.push_back({f[0], f[1], f[2]});
    m.faces.push_back({f[0], f[2], f[3]});
  }
  return m;
}

TEST(FitCamera, FramesThePointsWithinTheImage) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 5000; ++i) points.emplace_back(1.0 + u(rng), 0.5 * u(rng), 0.2 * u(rng));
  const Eigen::Vector3d eye(-1, -1, 0.8);
  const Camera c = FitCamera(eye, points, 640, 480);
  double lo_u = 1e9, hi_u = -1e9, lo_v = 1e9, hi_v = -1e9;
  size_t inside = 0;
  for (const auto& p : points) {
    const Eigen::Vector3d uv = ProjectCamera(c, c.world_to_camera * p);
    inside += uv.x() >= 0 && uv.x() <= 639 && uv.y() >= 0 && uv.y() <= 479;
    lo_u = std::min(lo_u, uv.x()), hi_u = std::max(hi_u, uv.x());
    lo_v = std::min(lo_v, uv.y()), hi_v = std::max(hi_v, uv.y());
  }
  EXPECT_GE(inside, points.size() * 99 / 100);
  EXPECT_TRUE(hi_u - lo_u > 0.85 * 640 || hi_v - lo_v > 0.85 * 480);  // fills one side
  // Up is up: the view is oblique, so world +z points up the image.
  const Eigen::Vector3d centre = MedianPoint(points);
  EXPECT_LT(ProjectCamera(c, c.world_to_camera * (centre + Eigen::Vector3d(0, 0, 0.1))).y(),
            ProjectCamera(c, c.world_to_camera * centre).y());
  EXPECT_THROW(FitCamera(eye, {Eigen::Vector3d::Constant(NAN)}, 640, 480), Error);
}

TEST(RenderPicture, ChoosesTheViewpointByTheRule) {
  PictureOptions o;
  o.width = 160;
  o.height = 120;
  Cloud plane = PicturePlane(1.0);
  // The origin lies outside the plane's bounds: a scanner's frame.
  EXPECT_NE(RenderPicture(plane, {}, o).view.find("origin"), std::string::npos);
  plane.sensor_origin = Eigen::Vector3d(0, 0, -0.5);
  Picture p = RenderPicture(plane, {}, o);
  EXPECT_NE(p.view.find("sensor"), std::string::npos);
  EXPECT_EQ(p.eye, Eigen::Vector3d(0, 0, -0.5));
  // Centred on the frame's zero with no sensor: an oblique view from above.
  Cloud centred = PicturePlane(0.0);
  p = RenderPicture(centred, {}, o);
  EXPECT_NE(p.view.find("oblique"), std::string::npos);
  EXPECT_GT(p.eye.z(), 0.1);
  o.viewpoint = Eigen::Vector3d(0.1, 0.2, 3);
  EXPECT_EQ(RenderPicture(centred, {}, o).eye, *o.viewpoint);
  EXPECT_THROW(RenderPicture(Cloud{}, {}, o), Error);
}

TEST(RenderPicture, DrawsTheOverlayWhereItIsOverTheScan) {
  PictureOptions o;
  o.width = 320;
  o.height = 240;
  o.labels = false;
  const Cloud plane = PicturePlane(1.0, 120);
  Overlay cube{"cube", PaletteColour(0), PictureCube(0.05f),
               Pose::FromAxisAngle({0, 0, 0}, {0.1, 0, 0.95})};
  const Picture p = RenderPicture(plane, {cube}, o);
  size_t scan = 0, overlay = 0;
  for (int id : p.frame.id) scan += id == 0, overlay += id == 1;
  EXPECT_GT(scan, 10000u);
  EXPECT_GT(overlay, 300u);
  const Eigen::Vector3d at =
      ProjectCamera(p.camera, p.camera.world_to_camera * Eigen::Vector3d(0.1, 0, 0.9));
  EXPECT_EQ(p.frame.id[size_t(std::lround(at.y())) * 320 + size_t(std::lround(at.x()))], 1);
  // The plane's points are spaced 3.4 mm; the splats close the gaps.
  EXPECT_NEAR(p.splat_m, 0.7 * 0.4 / 119, 1e-4);
  EXPECT_EQ(p.scan.size(), plane.size());
  EXPECT_EQ(p.scan_colours.size(), plane.size());
  EXPECT_NE(PaletteColour(0).r, PaletteColour(1).r);
}

TEST(Font, DrawsTextWhenAFontIsFound) {
  std::string why;
  const auto font = Font::Open(16, &why);
  if (!font) GTEST_SKIP() << why;
  EXPECT_GT(font->Width("mug"), 10);
  EXPECT_EQ(font->Width("a\nb"), font->Width("a?b"));  // control characters drawn as '?'
  Frame f(100, 30, Rgb{});
  font->Draw("mug", 5, 20, Rgb{255, 255, 255}, &f);
  size_t lit = 0;
  for (const Rgb& c : f.colour) lit += c.r > 128;
  EXPECT_GT(lit, 20u);
}

}  // namespace
}  // namespace evorec::render
