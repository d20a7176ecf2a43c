// Write-then-read round trips for every cloud and mesh format, and the LZF codec.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "io/cloud_io.h"
#include "io/lzf.h"
#include "core/random.h"
#include "io_test_util.h"

namespace evorec::io {
namespace {
using testing::TempDir;

Cloud RandomCloud(size_t n, bool normals, uint64_t seed) {
  SplitMix64 rng(seed);
  Cloud c;
  for (size_t i = 0; i < n; ++i) {
    c.points.emplace_back(float(rng.Uniform() * 2 - 1), float(rng.Uniform() * 3 + 1e-7),
                          float(rng.Uniform() * 1e3 - 500));
    if (normals)
      c.normals.push_back(Point(float(rng.Uniform() - 0.5), float(rng.Uniform() - 0.5), 0.3f).normalized());
  }
  return c;
}

void ExpectSameCloud(const Cloud& a, const Cloud& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.has_normals(), b.has_normals());
  for (size_t i = 0; i < a.size(); ++i) {
    // Text formats print the shortest exact float, binary copies bits: both are exact.
    ASSERT_EQ(a.points[i], b.points[i]) << "point " << i;
    if (a.has_normals()) {
      ASSERT_EQ(a.normals[i], b.normals[i]) << "normal " << i;
    }
  }
}

struct CloudCase {
  const char* name;
  const char* file;
  Format format;
  const char* info_format;
};

class CloudRoundTrip : public ::testing::TestWithParam<CloudCase> {};

TEST_P(CloudRoundTrip, PointsAndNormalsSurvive) {
  const CloudCase& c = GetParam();
  TempDir dir;
  for (bool normals : {false, true}) {
    const Cloud cloud = RandomCloud(1000, normals, 7);
    const std::string path = dir / c.file;
    WriteCloud(path, cloud, c.format);
    FileInfo info;
    const Cloud back = ReadCloud(path, &info);
    ExpectSameCloud(cloud, back);
    EXPECT_EQ(info.format, c.info_format);
    EXPECT_EQ(info.points, 1000u);
    EXPECT_EQ(info.fields.size(), normals ? 6u : 3u);
    const Bounds b = ComputeBounds(cloud.points);
    EXPECT_EQ(info.bounds.min, b.min);
    EXPECT_EQ(info.bounds.max, b.max);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Formats, CloudRoundTrip,
    ::testing::Values(CloudCase{"PcdAscii", "a.pcd", Format::kPcdAscii, "pcd ascii"},
                      CloudCase{"PcdBinary", "b.pcd", Format::kPcdBinary, "pcd binary"},
                      CloudCase{"PcdCompressed", "c.pcd", Format::kPcdBinaryCompressed,
                                "pcd binary_compressed"},
                      CloudCase{"PlyAscii", "a.ply", Format::kPlyAscii, "ply ascii"},
                      CloudCase{"PlyLE", "b.ply", Format::kPlyBinaryLE, "ply binary_little_endian"},
                      CloudCase{"PlyBE", "c.ply", Format::kPlyBinaryBE, "ply binary_big_endian"},
                      CloudCase{"Xyz", "a.xyz", Format::kXyz, "xyz"},
                      CloudCase{"Txt", "a.txt", Format::kAuto, "xyz"}),
    [](const ::testing::TestParamInfo<CloudCase>& i) { return std::string(i.param.name); });

TEST(CloudRoundTrip, NonFinitePointsAreKeptAndCounted) {
  TempDir dir;
  Cloud cloud = RandomCloud(10, false, 3);
  cloud.points[2].x() = std::numeric_limits<float>::quiet_NaN();
  cloud.points[5].z() = std::numeric_limits<float>::infinity();
  for (Format f : {Format::kPcdAscii, Format::kPcdBinary, Format::kPcdBinaryCompressed,
                   Format::kPlyAscii, Format::kPlyBinaryLE}) {
    const std::string path = dir / (f == Format::kPlyAscii || f == Format::kPlyBinaryLE ? "n.ply" : "n.pcd");
    WriteCloud(path, cloud, f);
    FileInfo info;
    const Cloud back = ReadCloud(path, &info);
    ASSERT_EQ(back.size(), 10u);
    EXPECT_TRUE(std::isnan(back.points[2].x()));
    EXPECT_TRUE(std::isinf(back.points[5].z()));
    EXPECT_EQ(info.nan_points, 1u);
    EXPECT_EQ(info.inf_points, 1u);
    EXPECT_FALSE(info.dense_flag);
  }
}

TEST(CloudRoundTrip, EmptyCloudAndViewpoint) {
  TempDir dir;
  Cloud empty;
  WriteCloud(dir / "e.pcd", empty);
  EXPECT_EQ(ReadCloud(dir / "e.pcd").size(), 0u);
  Cloud c = RandomCloud(5, false, 1);
  c.sensor_origin = Eigen::Vector3d(0.5, -1.25, 3);
  WriteCloud(dir / "v.pcd", c);
  const Cloud back = ReadCloud(dir / "v.pcd");
  ASSERT_TRUE(back.sensor_origin.has_value());
  EXPECT_EQ(*back.sensor_origin, *c.sensor_origin);
}

Mesh TwoTriangles() {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0.5f}};
  m.faces = {{0, 1, 2}, {1, 3, 2}};
  return m;
}

class MeshRoundTrip : public ::testing::TestWithParam<std::pair<const char*, Format>> {};

TEST_P(MeshRoundTrip, VerticesAndFacesSurvive) {
  TempDir dir;
  const Mesh m = TwoTriangles();
  const std::string path = dir / GetParam().first;
  WriteMesh(path, m, GetParam().second);
  EXPECT_TRUE(FileHasFaces(path));
  const Mesh back = ReadMesh(path);
  ASSERT_EQ(back.vertices.size(), m.vertices.size());  // STL corners are merged again
  ASSERT_EQ(back.faces.size(), m.faces.size());
  for (size_t f = 0; f < m.faces.size(); ++f)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(back.vertices[back.faces[f][size_t(k)]], m.vertices[m.faces[f][size_t(k)]]);
  const FileInfo info = Inspect(path);
  EXPECT_EQ(info.faces, 2u);
}

INSTANTIATE_TEST_SUITE_P(Formats, MeshRoundTrip,
                         ::testing::Values(std::make_pair("m.ply", Format::kPlyBinaryLE),
                                           std::make_pair("a.ply", Format::kPlyAscii),
                                           std::make_pair("be.ply", Format::kPlyBinaryBE),
                                           std::make_pair("m.obj", Format::kObj),
                                           std::make_pair("m.stl", Format::kStl),
                                           std::make_pair("a.stl", Format::kStlAscii)));

TEST(MeshRoundTrip, ExtensionPicksTheFormat) {
  TempDir dir;
  for (const char* name : {"x.ply", "x.obj", "x.stl"}) {
    WriteMesh(dir / name, TwoTriangles());
    EXPECT_EQ(ReadMesh(dir / name).faces.size(), 2u) << name;
  }
  EXPECT_EQ(Inspect(dir / "x.stl").format, "stl binary");
}

TEST(Lzf, RoundTripsAllKindsOfData) {
  SplitMix64 rng(5);
  for (size_t n : {0, 1, 2, 3, 31, 32, 33, 300, 70000}) {
    for (int kind = 0; kind < 3; ++kind) {
      std::string in(n, '\0');
      for (size_t i = 0; i < n; ++i)
        in[i] = kind == 0 ? char(rng.Next()) : kind == 1 ? char(i % 7) : char((i / 100) & 3);
      const std::string packed = LzfCompress(in);
      std::string out;
      ASSERT_TRUE(LzfDecompress(packed, n, &out)) << n << " " << kind;
      EXPECT_EQ(out, in);
      if (kind > 0 && n > 1000) {
        EXPECT_LT(packed.size(), n / 4);
      }
    }
  }
}

TEST(Lzf, CorruptStreamsAreRejectedWithinBounds) {
  std::string in(5000, 'a');
  for (size_t i = 0; i < in.size(); ++i) in[i] = char('a' + (i * 7919) % 13);
  const std::string packed = LzfCompress(in);
  std::string out;
  EXPECT_FALSE(LzfDecompress(packed, in.size() - 1, &out));
  EXPECT_FALSE(LzfDecompress(packed, in.size() + 1, &out));
  EXPECT_FALSE(LzfDecompress(packed.substr(0, packed.size() / 2), in.size(), &out));
  EXPECT_FALSE(LzfDecompress(std::string("\x20\x05", 2), 10, &out));  // reference before start
  // Every single-byte corruption must decode or fail cleanly (ASan/UBSan watch this).
  SplitMix64 rng(9);
  for (int trial = 0; trial < 2000; ++trial) {
    std::string bad = packed;
    bad[rng.Below(bad.size())] = char(rng.Next());
    LzfDecompress(bad, in.size(), &out);
    EXPECT_EQ(out.size(), in.size());
  }
}

}  // namespace
}  // namespace evorec::io
