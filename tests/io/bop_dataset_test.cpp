// ReadBopFrame and the model database's BOP mode: a synthetic dataset read back in metres, the
// bad inputs of bad-inputs.md for BOP files, and the real frame of ../shared/data/bop-frame.
#include "io/bop_dataset.h"

#include <gtest/gtest.h>

#include <cmath>

#include "bop_fixture.h"
#include "io/model_db.h"
#include "io_test_util.h"

namespace evorec::io {
namespace {
namespace fs = std::filesystem;
using testing::BopFixtureSpec;
using testing::TempDir;
using testing::Throws;
using testing::WriteBopDataset;
using testing::WriteText;

BopFrameId FixtureFrame(const TempDir& dir, const BopFixtureSpec& s = {}) {
  return {dir.path(), "test", s.scene_id, s.im_id};
}

TEST(BopDataset, DepthBecomesAnOrganizedCloudInMetres) {
  TempDir dir;
  const BopFixtureSpec spec;
  WriteBopDataset(dir.path(), spec);
  const BopFrame f = ReadBopFrame(FixtureFrame(dir));
  ASSERT_EQ(f.width, 64);
  ASSERT_EQ(f.height, 48);
  ASSERT_EQ(f.cloud.size(), 64u * 48u);
  EXPECT_DOUBLE_EQ(f.depth_scale, 0.1);
  ASSERT_TRUE(f.cloud.sensor_origin.has_value());
  EXPECT_EQ(*f.cloud.sensor_origin, Eigen::Vector3d::Zero());
  EXPECT_TRUE(std::isnan(f.cloud.points[0].x()));  // depth 0: no point
  EXPECT_EQ(f.depth_m[0], 0.0f);
  // Pixel (u, v) = (50, 40) at 0.8 m: x = (50 - 31.5) 0.8 / 60, y = (40 - 23.5) 0.8 / 62.
  const Point p = f.cloud.points[40 * 64 + 50];
  EXPECT_NEAR(p.z(), 0.8, 1e-6);
  EXPECT_NEAR(p.x(), 18.5 * 0.8 / 60, 1e-6);
  EXPECT_NEAR(p.y(), 16.5 * 0.8 / 62, 1e-6);
  EXPECT_NEAR(f.depth_m[40 * 64 + 50], 0.8, 1e-6);
  ASSERT_EQ(f.objects.size(), 1u);
  EXPECT_EQ(f.objects[0].obj_id, 1);
  EXPECT_TRUE(f.has_gt_info);
  EXPECT_DOUBLE_EQ(f.objects[0].visible_fraction, 0.75);
  EXPECT_NEAR((f.objects[0].model_to_camera.t - Eigen::Vector3d(0.01, -0.02, 0.6)).norm(), 0,
              1e-12);
  EXPECT_EQ(f.objects[0].model_to_camera.R(0, 1), -1.0);
  EXPECT_TRUE(f.warnings.empty());
}

TEST(BopDataset, MissingGtInfoIsAWarningNotAnError) {
  TempDir dir;
  BopFixtureSpec spec;
  spec.gt_info = false;
  WriteBopDataset(dir.path(), spec);
  const BopFrame f = ReadBopFrame(FixtureFrame(dir));
  EXPECT_FALSE(f.has_gt_info);
  EXPECT_DOUBLE_EQ(f.objects[0].visible_fraction, 1.0);
  ASSERT_EQ(f.warnings.size(), 1u);
  EXPECT_NE(f.warnings[0].find("visible fractions unknown"), std::string::npos);
}

TEST(BopDataset, ModelsInfoGivesDiameterSymmetriesAndIds) {
  TempDir dir;
  WriteBopDataset(dir.path());
  const ModelDatabase db = LoadModelDatabase(dir / "models");
  ASSERT_EQ(db.models.size(), 1u);
  const Model& m = db.models[0];
  EXPECT_EQ(m.name, "obj_000001");
  EXPECT_EQ(m.bop_obj_id, 1);
  EXPECT_TRUE(m.symmetric);
  EXPECT_NEAR(m.diameter, 0.12328828, 1e-8);
  ASSERT_EQ(m.symmetries_discrete.size(), 1u);
  EXPECT_EQ(m.symmetries_discrete[0].R(0, 0), -1.0);
  EXPECT_TRUE(m.symmetries_continuous.empty());
  const Bounds b = ComputeBounds(m.cloud);  // mm -> m
  EXPECT_NEAR(b.max.x(), 0.05, 1e-4);
  EXPECT_NEAR(b.min.z(), -0.02, 1e-4);
  const auto files = ModelDatabaseFiles(dir / "models");
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(fs::path(files[0]).filename(), "models_info.json");
}

TEST(BopDataset, ContinuousSymmetriesAreRead) {
  TempDir dir;
  WriteText(dir / "info.json",
            "{\"3\": {\"diameter\": 50, \"symmetries_continuous\": [{\"axis\": [0, 0, 2], "
            "\"offset\": [0, 5, 0]}]}}");
  const auto info = ReadBopModelsInfo(dir / "info.json");
  ASSERT_EQ(info.count(3), 1u);
  ASSERT_EQ(info.at(3).symmetries_continuous.size(), 1u);
  EXPECT_EQ(info.at(3).symmetries_continuous[0].axis, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(info.at(3).symmetries_continuous[0].offset.y(), 0.005, 1e-12);
  EXPECT_DOUBLE_EQ(info.at(3).diameter, 0.05);
}

// Rewrites one file of a fresh fixture, then expects ReadBopFrame to fail with `code` and `phrase`.
::testing::AssertionResult BopFails(const std::string& file, const std::string& text, ExitCode code,
                                    const std::string& phrase) {
  TempDir dir;
  const fs::path scene = WriteBopDataset(dir.path());
  if (text == "<delete>")
    fs::remove(scene / file);
  else
    WriteText(scene / file, text);
  return Throws([&] { ReadBopFrame(FixtureFrame(dir)); }, code, phrase);
}

TEST(BopDataset, BadInputsNameTheFileAndKey) {
  EXPECT_TRUE(BopFails("scene_camera.json", "<delete>", ExitCode::kNoInput, "scene_camera.json"));
  EXPECT_TRUE(BopFails("scene_gt.json", "<delete>", ExitCode::kNoInput, "scene_gt.json"));
  EXPECT_TRUE(
      BopFails("depth/000007.png", "<delete>", ExitCode::kNoInput, "depth image not found"));
  EXPECT_TRUE(
      BopFails("scene_camera.json", "{\"0\": {}}", ExitCode::kDataErr, "no entry for image 7"));
  EXPECT_TRUE(BopFails("scene_camera.json", "{\"7\": {\"depth_scale\": 1}}", ExitCode::kDataErr,
                       "missing key \"cam_K\""));
  EXPECT_TRUE(BopFails("scene_camera.json", "{\"7\": {\"cam_K\": [1, 0, 0], \"depth_scale\": 1}}",
                       ExitCode::kDataErr, "\"7\".cam_K: expected 9 numbers"));
  EXPECT_TRUE(
      BopFails("scene_camera.json",
               "{\"7\": {\"cam_K\": [60, 0, 31.5, 0, 60, 23.5, 0, 0, 1], \"depth_scale\": 0}}",
               ExitCode::kDataErr, "\"7\".depth_scale: expected a number > 0, found 0"));
  EXPECT_TRUE(BopFails("scene_camera.json",
                       "{\"7\": {\"cam_K\": [60, 0, 319.5, 0, 60, 239.5, 0, 0, 1]}}",
                       ExitCode::kDataErr, "principal point (319.5"));
  EXPECT_TRUE(BopFails("scene_camera.json", "{\"7\": ", ExitCode::kDataErr, "not valid JSON"));
  EXPECT_TRUE(BopFails("scene_gt.json",
                       "{\"7\": [{\"cam_R_m2c\": [1,0,0,0,1,0,0,0,1], \"obj_id\": 1}]}",
                       ExitCode::kDataErr, "\"7\"[0]: missing key \"cam_t_m2c\""));
  EXPECT_TRUE(BopFails(
      "scene_gt.json",
      "{\"7\": [{\"cam_R_m2c\": [2,0,0,0,1,0,0,0,1], \"cam_t_m2c\": [0,0,1], \"obj_id\": 1}]}",
      ExitCode::kDataErr, "not a rotation"));
  EXPECT_TRUE(
      BopFails("scene_gt_info.json", "{\"7\": []}", ExitCode::kDataErr, "expected a list of 1"));
  EXPECT_TRUE(BopFails("depth/000007.png", "ply\n", ExitCode::kDataErr, "not a PNG file"));
}

TEST(BopDataset, ImageSizeMustMatchTheDatasetCamera) {
  TempDir dir;
  WriteBopDataset(dir.path());
  WriteText(dir / "camera.json", "{\"width\": 640, \"height\": 480, \"fx\": 60}");
  EXPECT_TRUE(Throws([&] { ReadBopFrame(FixtureFrame(dir)); }, ExitCode::kDataErr,
                     "the depth image is 64x48, but"));
  WriteText(dir / "camera.json", "{\"width\": 64, \"height\": 48}");
  EXPECT_EQ(ReadBopFrame(FixtureFrame(dir)).width, 64);
}

TEST(BopDataset, MissingFoldersAndBadIds) {
  TempDir dir;
  WriteBopDataset(dir.path());
  EXPECT_TRUE(Throws(
      [&] {
        ReadBopFrame({dir / "nope", "test", 2, 7});
      },
      ExitCode::kNoInput, "BOP dataset folder not found"));
  EXPECT_TRUE(Throws(
      [&] {
        ReadBopFrame({dir.path(), "test", 3, 7});
      },
      ExitCode::kNoInput, "scene folder not found"));
  EXPECT_TRUE(Throws(
      [&] {
        ReadBopFrame({dir.path(), "test", -1, 7});
      },
      ExitCode::kUsage, "--scene-id"));
  EXPECT_TRUE(Throws(
      [&] {
        ReadBopFrame({dir.path(), "../x", 2, 7});
      },
      ExitCode::kUsage, "--split"));
  WriteText(dir / "models/models_info.json", "{\"1\": {\"diameter\": -3}}");
  EXPECT_TRUE(Throws([&] { LoadModelDatabase(dir / "models"); }, ExitCode::kDataErr,
                     "\"1\".diameter: expected a number > 0"));
  WriteText(dir / "models/models_info.json", "{\"2\": {\"diameter\": 3}}");
  EXPECT_TRUE(
      Throws([&] { LoadModelDatabase(dir / "models"); }, ExitCode::kNoInput, "obj_000002.ply"));
}

// ../shared/data/bop-frame: one real Primesense-class frame (mm) of a basket, obj 19.
TEST(BopDataset, RealFrameReadsInMetres) {
  const std::string root = std::string(EVOREC_DATA_DIR) + "/bop-frame";
  if (!fs::exists(root + "/test/000000/depth/000010.png")) GTEST_SKIP() << root << " is absent";
  const BopFrame f = ReadBopFrame({root, "test", 0, 10});
  ASSERT_EQ(f.width, 640);
  ASSERT_EQ(f.height, 480);
  size_t finite = 0;
  std::vector<Point> pts;
  for (const Point& p : f.cloud.points)
    if (p.allFinite()) ++finite, pts.push_back(p);
  EXPECT_GT(finite, 640u * 480u / 2);  // a Primesense frame has depth on most pixels
  const Bounds b = ComputeBounds(pts);
  EXPECT_GT(b.min.z(), 0.3);  // metres, not millimetres: a table scene 0.3 - 3 m away
  EXPECT_LT(b.max.z(), 3.5);
  ASSERT_EQ(f.objects.size(), 1u);
  EXPECT_EQ(f.objects[0].obj_id, 19);
  const ModelDatabase db = LoadModelDatabase(root + "/models");
  ASSERT_EQ(db.models.size(), 1u);
  EXPECT_EQ(db.models[0].bop_obj_id, 19);
  EXPECT_NEAR(db.models[0].diameter, 0.2533, 1e-4);
  EXPECT_FALSE(db.models[0].symmetric);
  // The GT pose puts the model inside the cloud's bounds, and its points near measured depth.
  const Pose& gt = f.objects[0].model_to_camera;
  const Eigen::Vector3d c = gt * db.models[0].centroid;
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(c[k], b.min[k]);
    EXPECT_LT(c[k], b.max[k]);
  }
  size_t in_front = 0, behind = 0;  // model points vs the depth at their pixel
  for (const Point& p : db.models[0].cloud.points) {
    const Eigen::Vector3d q = gt * (db.models[0].cloud.origin + p.cast<double>());
    const int u = int(std::lround(f.K(0, 0) * q.x() / q.z() + f.K(0, 2)));
    const int v = int(std::lround(f.K(1, 1) * q.y() / q.z() + f.K(1, 2)));
    if (u < 0 || v < 0 || u >= f.width || v >= f.height) continue;
    const float d = f.depth_m[size_t(v) * f.width + u];
    if (d == 0) continue;
    (q.z() < d - 0.02 ? in_front : behind)++;
  }
  // Model points cannot float in front of the measured surface (free space), except a few at
  // silhouettes and in the basket's weave.
  EXPECT_LT(double(in_front), 0.1 * double(in_front + behind)) << in_front << " / " << behind;
}

}  // namespace
}  // namespace evorec::io
