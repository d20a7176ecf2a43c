// LoadModelDatabase: folders with and without models.json, unit scaling, mesh sampling,
// normal estimation, deterministic downsampling, and the errors (cases 14 and 19, bad JSON).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>

#include "io/cloud_io.h"
#include "io/model_db.h"
#include "core/random.h"
#include "io_test_util.h"

namespace evorec::io {
namespace {
using testing::TempDir;
using testing::Throws;
using testing::WriteBytes;

// An axis-aligned cube of side `s` with outward winding, 12 triangles.
Mesh Cube(float s) {
  Mesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(s * float(i & 1), s * float((i >> 1) & 1), s * float(i >> 2));
  m.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
             {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

Cloud SphereCloud(size_t n, float r, uint64_t seed) {
  SplitMix64 rng(seed);
  Cloud c;
  while (c.size() < n) {
    const Eigen::Vector3d v(rng.Uniform() * 2 - 1, rng.Uniform() * 2 - 1, rng.Uniform() * 2 - 1);
    if (v.norm() > 0.1 && v.norm() <= 1) c.points.push_back((v.normalized() * r).cast<float>() + Point(1, 2, 3));
  }
  return c;
}

TEST(ModelDb, FolderWithoutJsonLoadsEveryModelSortedByName) {
  TempDir dir;
  WriteMesh(dir / "b_cube.ply", Cube(0.1f));
  WriteCloud(dir / "a_ball.pcd", SphereCloud(3000, 0.05f, 1));
  WriteCloud(dir / "c_ball.xyz", SphereCloud(500, 0.02f, 2));
  WriteBytes(dir / "notes.md", "not a model");
  WriteCloud(dir / ".hidden.pcd", SphereCloud(10, 1, 3));
  ModelLoadOptions opt;
  opt.mesh_points = 1500;
  const ModelDatabase db = LoadModelDatabase(dir.path(), opt);
  ASSERT_EQ(db.models.size(), 3u);
  EXPECT_EQ(db.models[0].name, "a_ball");
  EXPECT_EQ(db.models[1].name, "b_cube");
  EXPECT_EQ(db.models[2].name, "c_ball");
  const Model* cube = db.Find("b_cube");
  ASSERT_NE(cube, nullptr);
  EXPECT_EQ(cube->cloud.size(), 1500u);
  // Surface samples miss the exact corners, so the sampled diameter is a little short.
  EXPECT_LE(cube->diameter, 0.1 * std::sqrt(3.0) + 1e-6);
  EXPECT_GT(cube->diameter, 0.96 * 0.1 * std::sqrt(3.0));
  EXPECT_TRUE(cube->centroid.isApprox(Eigen::Vector3d(0.05, 0.05, 0.05), 2e-2));
  const Model* ball = db.Find("a_ball");
  ASSERT_NE(ball, nullptr);
  EXPECT_EQ(ball->cloud.size(), 3000u);
  EXPECT_NEAR(ball->diameter, 0.1, 2e-3);
  EXPECT_NEAR((ball->centroid - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 2e-3);
  for (const Model& m : db.models) {
    ASSERT_TRUE(m.cloud.has_normals()) << m.name;
    size_t outward = 0;
    for (size_t i = 0; i < m.cloud.size(); ++i) {
      ASSERT_NEAR(m.cloud.normals[i].norm(), 1.f, 1e-4f);
      if (m.cloud.normals[i].cast<double>().dot(m.cloud.points[i].cast<double>() - m.centroid) > 0) ++outward;
    }
    EXPECT_GT(double(outward) / double(m.cloud.size()), 0.98) << m.name;
  }
  EXPECT_EQ(db.Find("notes"), nullptr);
  // Same seed, same models.
  EXPECT_EQ(LoadModelDatabase(dir.path(), opt).models[1].cloud.points, cube->cloud.points);
}

TEST(ModelDb, JsonUnitsSymmetryPointsAndDownsampling) {
  TempDir dir;
  WriteMesh(dir / "cube_mm.stl", Cube(100.f));  // a 10 cm cube drawn in millimetres
  WriteCloud(dir / "ball.pcd", SphereCloud(5000, 0.05f, 4));
  WriteBytes(dir / "models.json",
             R"({"models": [{"name": "box", "file": "cube_mm.stl", "units": "mm", "points": 800},
                            {"name": "ball", "file": "ball.pcd", "symmetric": true, "units": "m"}]})");
  ModelLoadOptions opt;
  opt.max_points = 1000;
  const ModelDatabase db = LoadModelDatabase(dir.path(), opt);
  ASSERT_EQ(db.models.size(), 2u);
  EXPECT_EQ(db.models[0].name, "box");  // models.json order
  const Model& box = db.models[0];
  EXPECT_EQ(box.cloud.size(), 800u);
  EXPECT_FALSE(box.symmetric);
  EXPECT_LE(box.diameter, 0.1 * std::sqrt(3.0) + 1e-6);
  EXPECT_GT(box.diameter, 0.96 * 0.1 * std::sqrt(3.0));
  EXPECT_LE(ComputeBounds(box.cloud.points).max.maxCoeff(), 0.1 + 1e-6);
  EXPECT_GT(ComputeBounds(box.cloud.points).max.minCoeff(), 0.095);
  const Model& ball = db.models[1];
  EXPECT_TRUE(ball.symmetric);
  EXPECT_EQ(ball.cloud.size(), 1000u);
  EXPECT_EQ(LoadModelDatabase(dir.path(), opt).models[1].cloud.points, ball.cloud.points);
  opt.seed = 2;
  EXPECT_NE(LoadModelDatabase(dir.path(), opt).models[1].cloud.points, ball.cloud.points);
  EXPECT_TRUE(db.warnings.empty());
}

TEST(ModelDb, MalformedJsonNamesTheKey) {
  TempDir dir;
  WriteCloud(dir / "ball.pcd", SphereCloud(100, 0.05f, 4));
  auto load = [&](const std::string& json) {
    WriteBytes(dir / "models.json", json);
    return [&] { LoadModelDatabase(dir.path()); };
  };
  EXPECT_TRUE(Throws(load("{\"models\": [ {\"file\": \"ball.pcd\"} "), ExitCode::kDataErr, "not valid JSON"));
  EXPECT_TRUE(Throws(load("{\"model\": []}"), ExitCode::kDataErr, "models.json: models: expected"));
  EXPECT_TRUE(Throws(load("{\"models\": []}"), ExitCode::kDataErr, "array is empty"));
  EXPECT_TRUE(Throws(load("{\"models\": [{\"name\": \"x\"}]}"), ExitCode::kDataErr, "models[0].file: missing"));
  EXPECT_TRUE(Throws(load("{\"models\": [{\"file\": \"ball.pcd\", \"units\": \"inch\"}]}"),
                     ExitCode::kDataErr, "models[0].units: expected \"m\", \"cm\" or \"mm\", found \"inch\""));
  EXPECT_TRUE(Throws(load("{\"models\": [{\"file\": \"ball.pcd\", \"points\": -4}]}"),
                     ExitCode::kDataErr, "models[0].points"));
  EXPECT_TRUE(Throws(load("{\"models\": [{\"file\": \"ball.pcd\", \"symmetric\": \"yes\"}]}"),
                     ExitCode::kDataErr, "models[0].symmetric"));
  EXPECT_TRUE(Throws(load("{\"models\": [{\"file\": \"ball.pcd\"}, {\"file\": \"ball.pcd\"}]}"),
                     ExitCode::kDataErr, "models[1].name: duplicated model name \"ball\""));
  EXPECT_TRUE(Throws(load("{\"models\": [3]}"), ExitCode::kDataErr, "models[0]: expected an object"));
  EXPECT_TRUE(Throws(load("{\"models\": [{\"file\": \"gone.pcd\"}]}"), ExitCode::kNoInput, "gone.pcd"));
  load("{\"models\": [{\"file\": \"ball.pcd\", \"colour\": \"red\"}]}");
  const ModelDatabase db = LoadModelDatabase(dir.path());
  ASSERT_EQ(db.warnings.size(), 1u);
  EXPECT_NE(db.warnings[0].find("models[0].colour: unknown key"), std::string::npos);
}

TEST(ModelDb, Case14UnusableModels) {
  TempDir dir;
  auto only = [&](const Cloud& c) {
    TempDir* d = &dir;
    std::filesystem::remove_all(d->path() + "/m");
    std::filesystem::create_directory(d->path() + "/m");
    WriteCloud(d->path() + "/m/model.pcd", c);
    return [d] { LoadModelDatabase(d->path() + "/m"); };
  };
  EXPECT_TRUE(Throws(only(Cloud{{{0, 0, 0}, {1, 0, 0}}, {}, {}}), ExitCode::kDataErr,
                     "model unusable: 2 finite points"));
  Cloud line;
  for (int i = 0; i < 50; ++i) line.points.emplace_back(0.1f * float(i), 0.2f * float(i), 0.f);
  EXPECT_TRUE(Throws(only(line), ExitCode::kDataErr, "model unusable: all points lie on one line"));
  Cloud same;
  same.points.assign(10000, Point(1, 2, 3));
  EXPECT_TRUE(Throws(only(same), ExitCode::kDataErr, "model unusable: all 10000 points are identical"));
  Cloud nan;
  nan.points.assign(10, Point(std::nanf(""), 0, 0));
  nan.points.emplace_back(0, 0, 0);
  EXPECT_TRUE(Throws(only(nan), ExitCode::kDataErr, "model unusable: 1 finite points"));
  Mesh flat{{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}}};
  std::filesystem::remove_all(dir / "m");
  std::filesystem::create_directory(dir / "m");
  WriteMesh(dir / "m/flat.ply", flat);
  EXPECT_TRUE(Throws([&] { LoadModelDatabase(dir / "m"); }, ExitCode::kDataErr, "flat.ply: mesh has no face"));
}

TEST(ModelDb, Case19DuplicatedPointsWarn) {
  TempDir dir;
  Cloud c = SphereCloud(1000, 0.05f, 9);
  c.points.insert(c.points.end(), c.points.begin(), c.points.end());
  WriteCloud(dir / "dup.pcd", c);
  const ModelDatabase db = LoadModelDatabase(dir.path());
  ASSERT_EQ(db.models.size(), 1u);
  for (const Point& n : db.models[0].cloud.normals) ASSERT_TRUE(n.allFinite());
  ASSERT_FALSE(db.warnings.empty());
  EXPECT_NE(db.warnings[0].find("1000 of 2000 points are duplicates"), std::string::npos);
}

TEST(ModelDb, FolderErrors) {
  TempDir dir;
  EXPECT_TRUE(Throws([&] { LoadModelDatabase(dir / "missing"); }, ExitCode::kNoInput, "models folder not found"));
  EXPECT_TRUE(Throws([&] { LoadModelDatabase(dir.path()); }, ExitCode::kNoInput, "no model files"));
  WriteCloud(dir / "mug.pcd", SphereCloud(100, 0.05f, 1));
  EXPECT_TRUE(Throws([&] { LoadModelDatabase(dir / "mug.pcd"); }, ExitCode::kNoInput, "found a file"));
  WriteCloud(dir / "mug.ply", SphereCloud(100, 0.05f, 1));
  EXPECT_TRUE(Throws([&] { LoadModelDatabase(dir.path()); }, ExitCode::kDataErr,
                     "two model files are named \"mug\" (mug.pcd, mug.ply)"));
}

}  // namespace
}  // namespace evorec::io
