// LoadSceneModels: models.json's "units" scale the meshes to metres, as the model database does.
#include "scene/load.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/cloud_io.h"
#include "io/model_db.h"
#include "scene/mesh_builder.h"
#include "scene/models.h"

namespace evorec::scene {
namespace {

namespace fs = std::filesystem;

class LoadModels : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("evorec_scene_load_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(LoadModels, MeshesAndCloudsInMillimetresAreReadAsMetres) {
  const Mesh box = Box(Eigen::Vector3d(0.10, 0.08, 0.05), Eigen::Vector3d(0.02, -0.01, 0.025));
  Mesh box_mm = box;
  for (Point& p : box_mm.vertices) p *= 1000.0f;
  io::WriteMesh((dir_ / "box_m.ply").string(), box);
  io::WriteMesh((dir_ / "box_mm.ply").string(), box_mm);
  Cloud cloud_mm;
  cloud_mm.points = box_mm.vertices;
  io::WriteCloud((dir_ / "cloud_mm.xyz").string(), cloud_mm);
  std::ofstream((dir_ / "models.json").string())
      << R"({"models": [{"name": "in_m", "file": "box_m.ply", "units": "m"},
                       {"name": "in_mm", "file": "box_mm.ply", "units": "mm"},
                       {"name": "cloud_mm", "file": "cloud_mm.xyz", "units": "mm"}]})";

  const std::vector<SceneModel> models = LoadSceneModels(dir_.string());
  ASSERT_EQ(models.size(), 3u);
  const Bounds m = ComputeBounds(models[0].mesh.vertices);
  const Bounds mm = ComputeBounds(models[1].mesh.vertices);
  const Bounds cloud = ComputeBounds(models[2].mesh.vertices);
  EXPECT_EQ(models[1].mesh.faces, box.faces);
  EXPECT_TRUE(models[2].mesh.faces.empty());
  for (const Bounds* b : {&mm, &cloud}) {
    EXPECT_NEAR((b->min - m.min).norm(), 0.0, 1e-6);
    EXPECT_NEAR((b->max - m.max).norm(), 0.0, 1e-6);
  }
  EXPECT_LT(mm.Extent().maxCoeff(), 0.5);  // a box of 1e2 m would have passed unscaled

  // The same sizes as the database the recognizer reads: its diameter is over surface samples
  // (seeded per name), so a little under the box's diagonal, in metres for both.
  const io::ModelDatabase db = io::LoadModelDatabase(dir_.string());
  ASSERT_EQ(db.models.size(), 3u);
  EXPECT_EQ(db.models[1].scale, 0.001);
  const double diagonal = std::sqrt(0.10 * 0.10 + 0.08 * 0.08 + 0.05 * 0.05);
  for (const io::Model& model : db.models) {
    EXPECT_LE(model.diameter, diagonal + 1e-6) << model.name;
    EXPECT_GT(model.diameter, 0.97 * diagonal) << model.name;
  }
}

// The experiments build the built-in set in memory (io::ModelFromMesh); the CLI reads it from
// `evorec-scene models`' folder. The same samples, normals, centroids and diameters, so a seeded
// experiment row repeats with `evorec recognize` on the same target.
TEST_F(LoadModels, BuiltinSetInMemoryEqualsTheFolderTheCliReads) {
  WriteBuiltinModels(dir_.string(), false);
  const io::ModelDatabase db = io::LoadModelDatabase(dir_.string());
  const std::vector<BuiltinModel> builtin = BuiltinModels();
  ASSERT_EQ(db.models.size(), builtin.size());
  for (size_t i = 0; i < builtin.size(); ++i) {
    const io::Model m = io::ModelFromMesh(builtin[i].name, builtin[i].symmetric, builtin[i].mesh);
    const io::Model& f = db.models[i];
    SCOPED_TRACE(f.name);
    EXPECT_EQ(m.name, f.name);
    EXPECT_EQ(m.symmetric, f.symmetric);
    EXPECT_EQ(m.cloud.points, f.cloud.points);
    EXPECT_EQ(m.cloud.normals, f.cloud.normals);
    EXPECT_EQ(m.centroid, f.centroid);
    EXPECT_EQ(m.diameter, f.diameter);
  }
}

}  // namespace
}  // namespace evorec::scene
