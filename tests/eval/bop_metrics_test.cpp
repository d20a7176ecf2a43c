// BOP's MSSD, MSPD, VSD and average recall on hand-computed cases: a cylinder turned about its
// axis, known shifts in metres and pixels, VSD of the true pose and of one moved away.
#include "eval/bop_metrics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "eval/eval.h"
#include "io/png_io.h"
#include "render/raster.h"

namespace evorec::eval {
namespace {

// Points on a cylinder of radius r and height h about the model z axis.
std::vector<Eigen::Vector3d> CylinderPoints(double r, double h) {
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k < 5; ++k)
    for (int i = 0; i < 72; ++i) {
      const double a = 2 * M_PI * i / 72 + 0.013 * k;
      pts.emplace_back(r * std::cos(a), r * std::sin(a), h * (k / 4.0 - 0.5));
    }
  return pts;
}

Pose CameraPose(double x, double y, double z) {
  Pose p;
  p.R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  p.t = Eigen::Vector3d(x, y, z);
  return p;
}

Pose TurnedAboutZ(const Pose& p, double angle) {
  Pose turn;
  turn.R = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p * turn;
}

TEST(BopMetrics, SymmetryTransformsIncludeIdentityAndCompose) {
  EXPECT_EQ(SymmetryTransforms({}, {}).size(), 1u);
  Pose flip;
  flip.R = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  io::BopContinuousSymmetry axis;
  const auto all = SymmetryTransforms({flip}, {axis});
  EXPECT_EQ(all.size(), 2u * 315u);  // ceil(pi / 0.01) = 315 steps, times {identity, flip}
  EXPECT_TRUE(all[0].R.isApprox(Eigen::Matrix3d::Identity()));
  // A continuous symmetry about an axis through `offset` leaves points on that axis fixed.
  axis.offset = Eigen::Vector3d(0.1, 0.2, 0);
  for (const Pose& s : SymmetryTransforms({}, {axis}))
    EXPECT_LT((s * Eigen::Vector3d(0.1, 0.2, 0.7) - Eigen::Vector3d(0.1, 0.2, 0.7)).norm(), 1e-12);
}

TEST(BopMetrics, CylinderTurnedAboutItsAxisHasMssdZero) {
  const auto pts = CylinderPoints(0.05, 0.2);
  const auto syms = SymmetryTransforms({}, {io::BopContinuousSymmetry{}});
  const Pose gt = CameraPose(0.1, -0.05, 0.8);
  // A turn by a whole number of discretization steps is one of the symmetries: exactly 0.
  EXPECT_LT(Mssd(TurnedAboutZ(gt, 2 * M_PI * 100 / 315), gt, pts, syms), 1e-9);
  // Any other turn is within half a step of one: at most the chord r * 2 sin(pi / 630).
  const double off = Mssd(TurnedAboutZ(gt, 37.0 * M_PI / 180), gt, pts, syms);
  EXPECT_LE(off, 0.05 * 2 * std::sin(M_PI / 630) + 1e-12);
  // Without the symmetry the same turn costs the chord of 37 degrees.
  EXPECT_NEAR(Mssd(TurnedAboutZ(gt, 37.0 * M_PI / 180), gt, pts, {Pose::Identity()}),
              2 * 0.05 * std::sin(37.0 * M_PI / 360), 1e-9);
}

TEST(BopMetrics, ShiftGivesMssdEqualToTheShift) {
  const auto pts = CylinderPoints(0.05, 0.2);
  const Pose gt = CameraPose(0, 0, 1);
  Pose est = gt;
  est.t += Eigen::Vector3d(0.003, -0.004, 0);  // 5 mm
  EXPECT_NEAR(Mssd(est, gt, pts, {Pose::Identity()}), 0.005, 1e-12);
  EXPECT_NEAR(Mssd(est, gt, pts, SymmetryTransforms({}, {io::BopContinuousSymmetry{}})), 0.005,
              1e-12);
}

TEST(BopMetrics, MspdOfAShiftParallelToTheImageIsItsPixels) {
  // A flat square facing the camera at z = 1 m: a 1 cm shift in x moves every projection by
  // fx * 0.01 / 1 = 5 px.
  std::vector<Eigen::Vector3d> square;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j) square.emplace_back(0.02 * i, 0.02 * j, 0);
  Eigen::Matrix3d K;
  K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
  Pose gt;
  gt.t = Eigen::Vector3d(0.05, 0.02, 1.0);
  Pose est = gt;
  est.t.x() += 0.01;
  EXPECT_NEAR(Mspd(est, gt, K, square, {Pose::Identity()}), 5.0, 1e-9);
  EXPECT_NEAR(Mspd(gt, gt, K, square, {Pose::Identity()}), 0.0, 1e-12);
  EXPECT_EQ(MspdThresholdsPx(640).front(), 5.0);
  EXPECT_EQ(MspdThresholdsPx(1280).back(), 100.0);
}

// A 10 cm cube mesh about the model origin.
Mesh CubeMesh() {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? 0.05f : -0.05f, i & 2 ? 0.05f : -0.05f, i & 4 ? 0.05f : -0.05f);
  m.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
             {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

render::Intrinsics SmallCamera() {
  render::Intrinsics k;
  k.fx = k.fy = 200;
  k.cx = 79.5;
  k.cy = 59.5;
  k.width = 160;
  k.height = 120;
  return k;
}

Eigen::Matrix3d KOf(const render::Intrinsics& k) {
  Eigen::Matrix3d K;
  K << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1;
  return K;
}

TEST(BopMetrics, VsdIsZeroAtTheTruthAndOneFarAway) {
  const Mesh cube = CubeMesh();
  const render::Intrinsics k = SmallCamera();
  const Pose gt = CameraPose(0, 0, 0.6);
  const render::DepthImage test = render::RenderDepth(cube, gt, k);  // a perfect measurement
  const render::DepthImage at_gt = render::RenderDepth(cube, gt, k);
  const std::vector<double> taus = {0.005, 0.02, 0.05};
  for (double e : Vsd(test, at_gt, at_gt, KOf(k), kVsdDelta, taus)) EXPECT_EQ(e, 0.0);
  // Moved 30 cm sideways: no pixel of either visible surface overlaps the other.
  const render::DepthImage away = render::RenderDepth(cube, CameraPose(0.3, 0, 0.6), k);
  for (double e : Vsd(test, away, at_gt, KOf(k), kVsdDelta, taus)) EXPECT_EQ(e, 1.0);
  // Moved 1 cm towards the camera: the same pixels, every gap ~1 cm (> 5 mm, < 2 cm).
  const render::DepthImage nearer = render::RenderDepth(cube, CameraPose(0, 0, 0.59), k);
  const auto e = Vsd(test, nearer, at_gt, KOf(k), kVsdDelta, taus);
  EXPECT_GT(e[0], 0.9);
  EXPECT_LT(e[1], 0.1);
}

TEST(BopMetrics, AverageRecallOverBopThresholds) {
  // One cube instance in a scene whose measured depth is the cube at its true pose.
  const render::Intrinsics k = SmallCamera();
  const Pose gt = CameraPose(0, 0, 0.6);
  const std::string dir = ::testing::TempDir() + "/bop_ar_test";
  std::filesystem::create_directories(dir);
  const render::DepthImage measured = render::RenderDepth(CubeMesh(), gt, k);
  io::Image16 png;
  png.width = k.width;
  png.height = k.height;
  for (float d : measured.depth) png.pixels.push_back(uint16_t(std::lround(d * 1000)));  // mm
  io::WritePng16(dir + "/depth.png", png);
  Truth truth;
  truth.path = dir + "/truth.json";
  truth.objects.push_back({"cube", gt, 1.0});
  truth.camera = TruthCamera{KOf(k), k.width, k.height, "depth.png", 1.0};
  EvalModel cube;
  cube.name = "cube";
  cube.mesh = CubeMesh();
  for (const Point& p : cube.mesh.vertices) {
    cube.points.push_back(p);
    cube.bop_points.push_back(p.cast<double>());
  }
  cube.diameter = std::sqrt(3.0) * 0.1;
  const ModelMap models = {{"cube", cube}};
  Result r;
  r.path = dir + "/r.json";
  r.command = "detect";
  r.detections.push_back({"cube", 0.9, gt});
  SceneEval s = Evaluate(truth, r, models);
  auto j = ArJson(s.bop);
  EXPECT_EQ(j["bop_targets"], 1);
  EXPECT_DOUBLE_EQ(j["ar_mssd"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["ar_mspd"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["ar_vsd"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["ar"].get<double>(), 1.0);
  ASSERT_TRUE(s.objects[0].mssd.has_value());
  EXPECT_NEAR(*s.objects[0].mssd, 0.0, 1e-12);
  // Shifted along the optical axis by 0.12 diameters: MSSD = 0.12 d, correct for the 8
  // thresholds 0.15 .. 0.50 (AR_MSSD 0.8). BOP scores only the top-1 estimate per instance, so
  // a lower-scored exact second estimate changes nothing there, while evorec's ADD matching
  // (which passes over the failed first one) pairs the instance with it.
  r.detections[0].pose.t += Eigen::Vector3d(0, 0, 0.12 * cube.diameter);
  EXPECT_NEAR(*Evaluate(truth, r, models).objects[0].mssd, 0.12 * cube.diameter, 1e-9);
  r.detections.push_back({"cube", 0.5, gt});
  s = Evaluate(truth, r, models);
  j = ArJson(s.bop);
  EXPECT_EQ(s.objects[0].detection, std::optional<size_t>(1));
  EXPECT_NEAR(*s.objects[0].mssd, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(j["ar_mssd"].get<double>(), 0.8);
  EXPECT_LT(j["ar_vsd"].get<double>(), 1.0);
  // Without a camera in the truth only MSSD is scored; AR is not defined.
  truth.camera.reset();
  j = ArJson(Evaluate(truth, r, models).bop);
  EXPECT_TRUE(j["ar_vsd"].is_null());
  EXPECT_TRUE(j["ar"].is_null());
  EXPECT_DOUBLE_EQ(j["ar_mssd"].get<double>(), 0.8);
  std::filesystem::remove_all(dir);
}

// The truth's camera block: read back, and malformed ones are 65 naming the key.
TEST(BopMetrics, TruthCameraIsReadAndCheckedLikeAnyKey) {
  const std::string dir = ::testing::TempDir() + "/bop_camera_test";
  std::filesystem::create_directories(dir);
  auto truth_with = [&](const std::string& camera) {
    const std::string path = dir + "/t.json";
    std::ofstream(path) << "{\"objects\": [], \"camera\": " << camera
                        << ", \"bop\": {\"depth\": \"d.png\", \"depth_scale\": 0.1}}";
    return path;
  };
  const Truth t = ReadTruth(
      truth_with("{\"K\": [500, 0, 320, 0, 510, 240, 0, 0, 1], \"width\": 640, \"height\": 480}"));
  ASSERT_TRUE(t.camera.has_value());
  EXPECT_EQ(t.camera->K(1, 1), 510);
  EXPECT_EQ(t.camera->width, 640);
  EXPECT_EQ(t.camera->depth, "d.png");
  EXPECT_EQ(t.camera->depth_scale, 0.1);
  auto fails = [&](const std::string& camera, const std::string& phrase) {
    try {
      ReadTruth(truth_with(camera));
    } catch (const Error& e) {
      return e.code() == ExitCode::kDataErr &&
             std::string(e.what()).find(phrase) != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(fails("{\"K\": [500, 0, 320], \"width\": 640, \"height\": 480}",
                    "camera.K: expected 9 numbers"));
  EXPECT_TRUE(fails("{\"width\": 640, \"height\": 480}", "missing key \"K\""));
  EXPECT_TRUE(fails("{\"K\": [500, 0, 320, 0, 510, 240, 0, 0, 1], \"width\": 0, \"height\": 480}",
                    "whole numbers of pixels"));
  EXPECT_TRUE(fails("{\"K\": [0, 0, 320, 0, 510, 240, 0, 0, 1], \"width\": 640, \"height\": 480}",
                    "focal lengths"));
  // A depth image whose size is not the camera's is 65 when scored; a missing one 66.
  Truth small;
  small.path = dir + "/t.json";
  small.objects.push_back({"cube", Pose::Identity(), 1.0});
  small.camera = TruthCamera{Eigen::Matrix3d::Identity(), 640, 480, "d.png", 1.0};
  EvalModel cube;
  cube.mesh = CubeMesh();
  cube.bop_points = {Eigen::Vector3d::Zero()};
  cube.diameter = 0.17;
  SceneEval s;
  auto code = [&] {
    try {
      ScoreBop(small, Result{}, {{"cube", cube}}, {}, &s);
    } catch (const Error& e) {
      return e.code();
    }
    return ExitCode::kOk;
  };
  EXPECT_EQ(code(), ExitCode::kNoInput);
  io::Image16 png;
  png.width = 64;
  png.height = 48;
  png.pixels.assign(64 * 48, 500);
  io::WritePng16(dir + "/d.png", png);
  EXPECT_EQ(code(), ExitCode::kDataErr);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace evorec::eval
