// The real scans of ../shared/data (skipped when absent): PCL's Kinect PCDs (binary_compressed,
// organized, NaNs), Stanford range-grid PLYs and Tombari's binary meshes.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>

#include "io/cloud_io.h"
#include "io/model_db.h"

namespace evorec::io {
namespace {

std::string DataFile(const std::string& rel) {
  const std::string path = std::string(EVOREC_DATA_DIR) + "/" + rel;
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? path : "";
}

#define REQUIRE_DATA(var, rel)                                  \
  const std::string var = DataFile(rel);                        \
  if (var.empty()) GTEST_SKIP() << rel << " not found under " << EVOREC_DATA_DIR

// Load-time limits hold for optimized builds; Debug and sanitizer builds only report the time.
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
constexpr double kLoadLimitMs = 1000.0;
#else
constexpr double kLoadLimitMs = 1e9;
#endif

double MillisSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

TEST(RealData, MilkPcdIsBinaryCompressed) {
  REQUIRE_DATA(path, "pcl-kinect/milk.pcd");
  FileInfo info;
  const Cloud c = ReadCloud(path, &info);
  EXPECT_EQ(info.format, "pcd binary_compressed");
  EXPECT_EQ(c.size(), 13704u);
  EXPECT_EQ(info.nan_points, 0u);
  const Bounds b = info.bounds;
  // A milk carton about 1 m from the Kinect: tens of centimetres across.
  EXPECT_GT(b.Extent().norm(), 0.05);
  EXPECT_LT(b.Extent().norm(), 0.5);
  EXPECT_GT(b.max.z(), 0.3);
}

TEST(RealData, KinectSceneIsOrganizedWithNaNsAndLoadsFast) {
  REQUIRE_DATA(path, "pcl-kinect/milk_cartoon_all_small_clorox.pcd");
  const auto t0 = std::chrono::steady_clock::now();
  FileInfo info;
  const Cloud c = ReadCloud(path, &info);
  const double ms = MillisSince(t0);
  EXPECT_EQ(c.size(), 307200u);
  EXPECT_EQ(info.width, 640u);
  EXPECT_EQ(info.height, 480u);
  EXPECT_GT(info.nan_points, 0u);
  EXPECT_FALSE(info.dense_flag);
  // README: about 241k finite points.
  EXPECT_NEAR(double(c.size() - info.nan_points), 241e3, 5e3);
  EXPECT_EQ(info.fields, (std::vector<std::string>{"x", "y", "z", "rgba"}));
  EXPECT_LT(ms, kLoadLimitMs);
  std::printf("kinect scene load: %.1f ms\n", ms);
}

TEST(RealData, MilkIsACropOfTheScene) {
  REQUIRE_DATA(scene_path, "pcl-kinect/milk_cartoon_all_small_clorox.pcd");
  REQUIRE_DATA(milk_path, "pcl-kinect/milk.pcd");
  const Cloud scene = ReadCloud(scene_path), milk = ReadCloud(milk_path);
  // Identity ground truth: the crop's points are scene points.
  size_t found = 0;
  for (size_t i = 0; i < milk.size(); i += 1000)
    for (const Point& p : scene.points)
      if (p == milk.points[i]) {
        ++found;
        break;
      }
  EXPECT_EQ(found, (milk.size() + 999) / 1000);
}

TEST(RealData, BunnyRangeGridIsSkipped) {
  REQUIRE_DATA(path, "stanford-bunny/bun000.ply");
  FileInfo info;
  const Cloud c = ReadCloud(path, &info);
  EXPECT_EQ(info.format, "ply ascii");
  EXPECT_EQ(c.size(), 40256u);
  EXPECT_EQ(info.faces, 0u);
  EXPECT_FLOAT_EQ(c.points[0].x(), -0.06325f);
  EXPECT_FLOAT_EQ(c.points[0].z(), 0.0420873f);
}

TEST(RealData, BunnyZipperMeshLoadsFast) {
  REQUIRE_DATA(path, "stanford-bunny/bun_zipper.ply");
  const auto t0 = std::chrono::steady_clock::now();
  const Mesh m = ReadMesh(path);
  const double ms = MillisSince(t0);
  EXPECT_EQ(m.vertices.size(), 35947u);
  EXPECT_EQ(m.faces.size(), 69451u);
  EXPECT_FLOAT_EQ(m.vertices[0].x(), -0.0378297f);
  EXPECT_LT(ms, kLoadLimitMs);
  std::printf("bun_zipper.ply (3 MB ascii) load: %.1f ms\n", ms);
}

TEST(RealData, TombariBinaryMesh) {
  REQUIRE_DATA(path, "tombari-retrieval/models/bunny/bun_zipper_0.ply");
  FileInfo info;
  const Cloud c = ReadCloud(path, &info);
  EXPECT_EQ(info.format, "ply binary_little_endian");
  EXPECT_EQ(c.size(), 34834u);
  EXPECT_EQ(info.faces, 69451u);
  EXPECT_TRUE(info.dense_flag);
}

TEST(RealData, ModelDatabaseOverRealFiles) {
  REQUIRE_DATA(milk, "pcl-kinect/milk.pcd");
  REQUIRE_DATA(scan, "stanford-bunny/bun000.ply");
  REQUIRE_DATA(dragon, "tombari-retrieval/models/dragon/dragon_vrip_res2_0.ply");
  // Symlinks, not copies: the data stays where it is.
  char tmpl[] = "/tmp/evorec_io_db_XXXXXX";
  const std::string dir = ::mkdtemp(tmpl);
  ASSERT_EQ(::symlink(milk.c_str(), (dir + "/milk.pcd").c_str()), 0);
  ASSERT_EQ(::symlink(scan.c_str(), (dir + "/bunny_scan.ply").c_str()), 0);
  ASSERT_EQ(::symlink(dragon.c_str(), (dir + "/dragon.ply").c_str()), 0);
  const auto t0 = std::chrono::steady_clock::now();
  const ModelDatabase db = LoadModelDatabase(dir);
  const double ms = MillisSince(t0);
  std::printf("model database (milk 13.7k pts + bun000 40k pts with normal estimation, dragon "
              "mesh sampled): %.0f ms\n", ms);
  ASSERT_EQ(db.models.size(), 3u);
  EXPECT_EQ(db.models[0].name, "bunny_scan");
  EXPECT_EQ(db.models[0].cloud.size(), 40256u);
  EXPECT_EQ(db.models[1].name, "dragon");
  EXPECT_EQ(db.models[1].cloud.size(), ModelLoadOptions().mesh_points);
  EXPECT_EQ(db.models[2].name, "milk");
  for (const Model& m : db.models) {
    ASSERT_TRUE(m.cloud.has_normals());
    for (const Point& n : m.cloud.normals) ASSERT_NEAR(n.norm(), 1.f, 1e-4f);
    EXPECT_GT(m.diameter, 0.1) << m.name;
    EXPECT_LT(m.diameter, 0.5) << m.name;
  }
  EXPECT_LT(ms, 10 * kLoadLimitMs);
  for (const char* f : {"/milk.pcd", "/bunny_scan.ply", "/dragon.ply"}) ::unlink((dir + f).c_str());
  ::rmdir(dir.c_str());
}

}  // namespace
}  // namespace evorec::io
