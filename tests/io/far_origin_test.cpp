// bad-inputs.md case 18 at the file level: clouds and meshes 1e6 m from zero keep sub-millimetre
// precision through every reader and writer (a double origin plus float offsets), and clouds
// near zero are read and written exactly as before (no origin, float fields).
#include <gtest/gtest.h>

#include <cmath>

#include "core/random.h"
#include "io/cloud_io.h"
#include "io_test_util.h"

namespace evorec::io {
namespace {
using testing::TempDir;

const Eigen::Vector3d kFar(1e6, -2e6, 3e6);

// Points of a 0.3 m object at kFar with sub-millimetre detail, in double.
std::vector<Eigen::Vector3d> FarPoints(size_t n, uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<Eigen::Vector3d> p;
  for (size_t i = 0; i < n; ++i)
    p.push_back(kFar + Eigen::Vector3d(rng.Uniform(), rng.Uniform(), rng.Uniform()) * 0.3 +
                Eigen::Vector3d::Constant(1.234567e-4));
  return p;
}

double MaxError(const Cloud& c, const std::vector<Eigen::Vector3d>& truth) {
  double worst = 0;
  for (size_t i = 0; i < truth.size(); ++i) worst = std::max(worst, (Absolute(c, i) - truth[i]).norm());
  return worst;
}

struct FarCase {
  const char* file;
  Format format;
};

class FarCloudRoundTrip : public ::testing::TestWithParam<FarCase> {};

TEST_P(FarCloudRoundTrip, KeepsSubMillimetrePrecisionAt1e6Metres) {
  TempDir dir;
  const std::vector<Eigen::Vector3d> truth = FarPoints(500, 3);
  Cloud cloud = FromAbsolute(truth);
  ASSERT_FALSE(cloud.origin.isZero());
  ASSERT_LT(MaxError(cloud, truth), 1e-6);  // float offsets of < 1 m: ~1e-8 m
  cloud.sensor_origin = kFar + Eigen::Vector3d(0.1, 0.2, 0.3);
  const std::string path = dir / GetParam().file;
  WriteCloud(path, cloud, GetParam().format);
  FileInfo info;
  const Cloud back = ReadCloud(path, &info);
  ASSERT_EQ(back.size(), truth.size());
  EXPECT_FALSE(back.origin.isZero());
  EXPECT_LT((back.origin - kFar).norm(), 1.0) << "origin " << back.origin.transpose();
  EXPECT_LT(MaxError(back, truth), 1e-6);  // float would give 0.06-0.25 m here
  // The reported bounds are in file coordinates.
  EXPECT_NEAR(info.bounds.min.x(), kFar.x(), 0.31);
  EXPECT_NEAR(info.bounds.max.z(), kFar.z(), 0.31);
  if (GetParam().format == Format::kPcdBinary || GetParam().format == Format::kPcdAscii) {
    ASSERT_TRUE(back.sensor_origin.has_value());
    EXPECT_LT((*back.sensor_origin - *cloud.sensor_origin).norm(), 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, FarCloudRoundTrip,
                         ::testing::Values(FarCase{"a.pcd", Format::kPcdAscii}, FarCase{"b.pcd", Format::kPcdBinary},
                                           FarCase{"c.pcd", Format::kPcdBinaryCompressed},
                                           FarCase{"d.ply", Format::kPlyAscii}, FarCase{"e.ply", Format::kPlyBinaryLE},
                                           FarCase{"f.ply", Format::kPlyBinaryBE}, FarCase{"g.xyz", Format::kXyz},
                                           FarCase{"h.obj", Format::kObj}),
                         [](const auto& info) { return std::string(info.param.file).substr(0, 1); });

TEST(FarOrigin, WritersUseDoubleFieldsOnlyForCloudsWithAnOrigin) {
  Cloud near;
  near.points = {{0.1f, 0.2f, 0.3f}, {1, 2, 3}, {4, 5, 6}};
  EXPECT_NE(EncodeCloud(near, Format::kPcdAscii).find("SIZE 4 4 4\n"), std::string::npos);
  EXPECT_NE(EncodeCloud(near, Format::kPlyAscii).find("property float x"), std::string::npos);
  const Cloud far = FromAbsolute(FarPoints(3, 1));
  EXPECT_NE(EncodeCloud(far, Format::kPcdAscii).find("SIZE 8 8 8\n"), std::string::npos);
  EXPECT_NE(EncodeCloud(far, Format::kPlyBinaryLE).find("property double x"), std::string::npos);
}

TEST(FarOrigin, DoublePcdFromAnotherWriterIsReadInDouble) {
  // What PCL writes for a geo-referenced scan: x y z as F 8.
  std::string s =
      "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n";
  const double v[6] = {1000000.0001, -1000000.0002, 1000000.0003, 1000000.2501, -999999.9, 1000000.5};
  s.append(reinterpret_cast<const char*>(v), sizeof v);
  const Cloud c = ParseBytes("geo.pcd", s).cloud;
  ASSERT_EQ(c.size(), 2u);
  EXPECT_LT((Absolute(c, 0) - Eigen::Vector3d(v[0], v[1], v[2])).norm(), 1e-7);
  EXPECT_LT((Absolute(c, 1) - Eigen::Vector3d(v[3], v[4], v[5])).norm(), 1e-7);
}

TEST(FarOrigin, AsciiXyzAt1e6IsExactToTheMicrometre) {
  const Cloud c = ParseBytes("scan.xyz", "1000000.000001 5 -3000000.25\n1000000.5 5.5 -3000000\n").cloud;
  EXPECT_NEAR(Absolute(c, 0).x(), 1000000.000001, 1e-7);
  EXPECT_NEAR(Absolute(c, 0).z(), -3000000.25, 1e-7);
  EXPECT_NEAR(Absolute(c, 1).x(), 1000000.5, 1e-7);
}

TEST(FarOrigin, FloatFileFarFromZeroGetsAnOriginLosingNothing) {
  // Float fields at 1e6 m are already quantized to 1/16 m in the file; reading them with an
  // origin keeps exactly those values.
  Cloud c;
  for (int i = 0; i < 10; ++i) c.points.emplace_back(1e6f + 0.0625f * float(i), 5.f, -2e6f);
  const Cloud back = ParseBytes("f.pcd", EncodeCloud(c, Format::kPcdBinary)).cloud;
  EXPECT_FALSE(back.origin.isZero());
  for (size_t i = 0; i < c.size(); ++i) EXPECT_EQ(Absolute(back, i), c.points[i].cast<double>());
}

TEST(FarOrigin, OneOutlierDoesNotMoveTheOriginOfACloudNearZero) {
  Cloud c;
  for (int i = 0; i < 100; ++i) c.points.emplace_back(0.001f * float(i), 0.5f, 1.0f);
  c.points.emplace_back(1e30f, 1e30f, -1e30f);
  const Cloud back = ParseBytes("o.pcd", EncodeCloud(c, Format::kPcdBinary)).cloud;
  EXPECT_TRUE(back.origin.isZero()) << back.origin.transpose();
  for (size_t i = 0; i < c.size(); ++i) EXPECT_EQ(back.points[i], c.points[i]);
}

TEST(FarOrigin, MeshesKeepTheirOriginThroughPlyObjAndAsciiStl) {
  TempDir dir;
  const std::vector<Eigen::Vector3d> truth = {kFar, kFar + Eigen::Vector3d(0.1001, 0, 0),
                                              kFar + Eigen::Vector3d(0, 0.2002, 0.0003)};
  const Cloud v = FromAbsolute(truth);
  const Mesh mesh{v.points, {{0, 1, 2}}, v.origin};
  for (const char* name : {"m.ply", "m.obj"}) {
    WriteMesh(dir / name, mesh);
    const Mesh back = ReadMesh(dir / name);
    ASSERT_EQ(back.vertices.size(), 3u) << name;
    ASSERT_EQ(back.faces.size(), 1u) << name;
    for (size_t i = 0; i < 3; ++i)
      EXPECT_LT((back.origin + back.vertices[i].cast<double>() - truth[i]).norm(), 1e-6) << name;
  }
  WriteMesh(dir / "m.stl", mesh, Format::kStlAscii);
  const Mesh stl = ReadMesh(dir / "m.stl");
  ASSERT_EQ(stl.vertices.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    bool found = false;
    for (const Point& p : stl.vertices) found = found || (stl.origin + p.cast<double>() - truth[i]).norm() < 1e-6;
    EXPECT_TRUE(found) << "vertex " << i;
  }
  // Sampling a far mesh gives a far cloud with the same origin.
  const Cloud samples = SampleMesh(ReadMesh(dir / "m.ply"), 50, 1);
  EXPECT_FALSE(samples.origin.isZero());
  EXPECT_LT((Centroid(samples) - kFar).norm(), 0.3);
}

}  // namespace
}  // namespace evorec::io
