// bad-inputs.md cases 1-12 and 26 for the readers: each malformed file gives Error with the
// right exit code and a message naming what is wrong (and where); nothing crashes.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>

#include "io/cloud_io.h"
#include "core/random.h"
#include "io_test_util.h"

namespace evorec::io {
namespace {
using testing::Slurp;
using testing::TempDir;
using testing::Throws;
using testing::WriteBytes;

auto Read(const std::string& path) {
  return [path] { ReadCloud(path); };
}

std::string PcdHeader(const std::string& fields_to_data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n" + fields_to_data;
}

const char* kXyzHeader =
    "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
    "POINTS 3\n";

// --- 1: missing, directory, unreadable -------------------------------------------------------
TEST(BadInput, Case1MissingDirectoryUnreadable) {
  TempDir dir;
  EXPECT_TRUE(Throws(Read(dir / "nope.pcd"), ExitCode::kNoInput, "No such file"));
  EXPECT_TRUE(Throws(Read(dir.path()), ExitCode::kNoInput, "is a directory"));
  WriteBytes(dir / "locked.pcd", PcdHeader(kXyzHeader) + "DATA ascii\n1 2 3\n4 5 6\n7 8 9\n");
  ::chmod((dir / "locked.pcd").c_str(), 0);
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: permissions are not enforced";
  EXPECT_TRUE(Throws(Read(dir / "locked.pcd"), ExitCode::kNoInput, "Permission denied"));
}

// --- 2: empty file ---------------------------------------------------------------------------
TEST(BadInput, Case2EmptyFile) {
  TempDir dir;
  for (const char* name : {"e.pcd", "e.ply", "e.xyz", "e.obj", "e.stl"}) {
    WriteBytes(dir / name, "");
    EXPECT_TRUE(Throws(Read(dir / name), ExitCode::kDataErr, "empty file")) << name;
  }
}

// --- 3: wrong magic --------------------------------------------------------------------------
TEST(BadInput, Case3ContentIsSniffed) {
  TempDir dir;
  const std::string png("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x10", 20);
  WriteBytes(dir / "photo.ply", png);
  EXPECT_TRUE(Throws(Read(dir / "photo.ply"), ExitCode::kDataErr, "PNG image"));
  WriteBytes(dir / "photo.pcd", png);
  EXPECT_TRUE(Throws(Read(dir / "photo.pcd"), ExitCode::kDataErr, "PNG image"));
  WriteCloud(dir / "real.ply", Cloud{{{1, 2, 3}}, {}, {}}, Format::kPlyAscii);
  WriteBytes(dir / "cloud.pcd", Slurp(dir / "real.ply"));
  EXPECT_TRUE(Throws(Read(dir / "cloud.pcd"), ExitCode::kDataErr, "content is a PLY file"));
  WriteCloud(dir / "real.pcd", Cloud{{{1, 2, 3}}, {}, {}});
  WriteBytes(dir / "cloud.ply", Slurp(dir / "real.pcd"));
  EXPECT_TRUE(Throws(Read(dir / "cloud.ply"), ExitCode::kDataErr, "content is a PCD file"));
  WriteBytes(dir / "cloud.stl", Slurp(dir / "real.pcd"));
  EXPECT_TRUE(Throws(Read(dir / "cloud.stl"), ExitCode::kDataErr, "content is a PCD file"));
  WriteBytes(dir / "text.ply", "hello world\n");
  EXPECT_TRUE(Throws(Read(dir / "text.ply"), ExitCode::kDataErr, "starts with 'hello world'"));
  // Without a telling extension the content decides.
  WriteBytes(dir / "cloud.dat", Slurp(dir / "real.ply"));
  EXPECT_EQ(ReadCloud(dir / "cloud.dat").size(), 1u);
  WriteBytes(dir / "noise.bin", std::string("\0\1\2\3garbage", 11));
  EXPECT_TRUE(Throws(Read(dir / "noise.bin"), ExitCode::kDataErr, "cannot tell the format"));
}

// --- 4: PCD header keys ----------------------------------------------------------------------
TEST(BadInput, Case4PcdHeaderKeys) {
  TempDir dir;
  WriteBytes(dir / "a.pcd", PcdHeader("FIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\n"
                                      "DATA ascii\n1 2 3\n"));
  EXPECT_TRUE(Throws(Read(dir / "a.pcd"), ExitCode::kDataErr, "header line 3: FIELDS has no x y z"));
  WriteBytes(dir / "b.pcd", PcdHeader(kXyzHeader));
  EXPECT_TRUE(Throws(Read(dir / "b.pcd"), ExitCode::kDataErr, "no DATA line"));
  WriteBytes(dir / "c.pcd", PcdHeader(std::string(kXyzHeader) + "DATA zip\n"));
  EXPECT_TRUE(Throws(Read(dir / "c.pcd"), ExitCode::kDataErr, "header line 11: unknown DATA 'zip'"));
  WriteBytes(dir / "d.pcd", PcdHeader(std::string(kXyzHeader) + "WIDTH 3\nDATA ascii\n"));
  EXPECT_TRUE(Throws(Read(dir / "d.pcd"), ExitCode::kDataErr,
                     "header line 11: duplicated key WIDTH (first on line 7)"));
  WriteBytes(dir / "e.pcd", PcdHeader(std::string(kXyzHeader) + "COLOUR 1\nDATA ascii\n"));
  EXPECT_TRUE(Throws(Read(dir / "e.pcd"), ExitCode::kDataErr, "unknown key 'COLOUR'"));
}

// --- 5: WIDTH*HEIGHT != POINTS, HEIGHT 0 -----------------------------------------------------
TEST(BadInput, Case5PcdCounts) {
  TempDir dir;
  WriteBytes(dir / "a.pcd", PcdHeader("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\n"
                                      "POINTS 3\nDATA ascii\n1 2 3\n1 2 3\n1 2 3\n"));
  EXPECT_TRUE(Throws(Read(dir / "a.pcd"), ExitCode::kDataErr, "WIDTH*HEIGHT is 2*2 = 4"));
  WriteBytes(dir / "b.pcd", PcdHeader("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 0\n"
                                      "POINTS 0\nDATA ascii\n"));
  EXPECT_TRUE(Throws(Read(dir / "b.pcd"), ExitCode::kDataErr, "HEIGHT is 0"));
  WriteBytes(dir / "c.pcd", PcdHeader("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                      "WIDTH 4294967296\nHEIGHT 4294967297\nDATA binary\n"));
  EXPECT_TRUE(Throws(Read(dir / "c.pcd"), ExitCode::kDataErr, "WIDTH*HEIGHT overflows"));
}

// --- 6: a 300-byte file claiming 4e9 points --------------------------------------------------
TEST(BadInput, Case6HugeClaimIsRejectedBeforeAllocating) {
  TempDir dir;
  std::string pcd = PcdHeader("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4000000000\n"
                              "HEIGHT 1\nPOINTS 4000000000\nDATA binary\n");
  pcd.resize(300, '\0');
  WriteBytes(dir / "huge.pcd", pcd);
  EXPECT_TRUE(Throws(Read(dir / "huge.pcd"), ExitCode::kDataErr, "needs 48 GB, file has 300 B"));
  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n"
                    "property float x\nproperty float y\nproperty float z\nend_header\n";
  ply.resize(300, '\0');
  WriteBytes(dir / "huge.ply", ply);
  EXPECT_TRUE(Throws(Read(dir / "huge.ply"), ExitCode::kDataErr, "needs 48 GB, file has 300 B"));
  // ASCII bodies need at least two bytes per value.
  std::string ascii = "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\n"
                      "property float y\nproperty float z\nend_header\n1 2 3\n";
  WriteBytes(dir / "huge_ascii.ply", ascii);
  EXPECT_TRUE(Throws(Read(dir / "huge_ascii.ply"), ExitCode::kDataErr, "needs 12 GB"));
  std::string faces = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
                      "property float y\nproperty float z\nelement face 4000000000\n"
                      "property list uchar int vertex_indices\nend_header\n" +
                      std::string(12, '\0');
  WriteBytes(dir / "huge_faces.ply", faces);
  EXPECT_TRUE(Throws(Read(dir / "huge_faces.ply"), ExitCode::kDataErr, "needs 4 GB"));
  std::string stl(84, '\0');
  const uint32_t n = 4000000000u;
  std::memcpy(&stl[80], &n, 4);
  WriteBytes(dir / "huge.stl", stl);
  EXPECT_TRUE(Throws(Read(dir / "huge.stl"), ExitCode::kDataErr, "needs 200 GB, file has 84 B"));
}

// --- 7: truncated binary payloads ------------------------------------------------------------
TEST(BadInput, Case7TruncatedPayload) {
  TempDir dir;
  Cloud cloud;
  for (int i = 0; i < 1000; ++i) cloud.points.emplace_back(float(i), 1.f, 2.f);
  WriteCloud(dir / "full.pcd", cloud, Format::kPcdBinary);
  std::string bytes = Slurp(dir / "full.pcd");
  WriteBytes(dir / "cut.pcd", bytes.substr(0, bytes.size() - 6000));
  EXPECT_TRUE(Throws(Read(dir / "cut.pcd"), ExitCode::kDataErr, "expected 12000 bytes of data, found 6000"));
  WriteCloud(dir / "full.ply", cloud, Format::kPlyBinaryLE);
  bytes = Slurp(dir / "full.ply");
  WriteBytes(dir / "cut.ply", bytes.substr(0, bytes.size() - 5));
  EXPECT_TRUE(Throws(Read(dir / "cut.ply"), ExitCode::kDataErr, "expected 12000 bytes of data, found 11995"));
  Mesh mesh{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 1}}};
  WriteMesh(dir / "mesh.ply", mesh);
  bytes = Slurp(dir / "mesh.ply");
  WriteBytes(dir / "cut_mesh.ply", bytes.substr(0, bytes.size() - 3));
  EXPECT_TRUE(Throws(Read(dir / "cut_mesh.ply"), ExitCode::kDataErr, "expected 12 bytes, found 9"));
  WriteMesh(dir / "mesh.stl", mesh);
  bytes = Slurp(dir / "mesh.stl");
  WriteBytes(dir / "cut.stl", bytes.substr(0, bytes.size() - 10));
  EXPECT_TRUE(Throws(Read(dir / "cut.stl"), ExitCode::kDataErr, "expected 100 bytes of data, found 90"));
  WriteCloud(dir / "full.xyz", cloud);
  WriteCloud(dir / "ascii.pcd", cloud, Format::kPcdAscii);
  bytes = Slurp(dir / "ascii.pcd");
  size_t cut = bytes.size() - 1;
  for (int lines = 0; lines < 10; ++lines) cut = bytes.rfind('\n', cut - 1);
  WriteBytes(dir / "cut_ascii.pcd", bytes.substr(0, cut + 1));
  EXPECT_TRUE(Throws(Read(dir / "cut_ascii.pcd"), ExitCode::kDataErr, "data lines (POINTS), found"));
}

// Every truncation of every binary format fails cleanly (or loads, when nothing was lost).
TEST(BadInput, Case7EveryTruncationFailsCleanly) {
  TempDir dir;
  Cloud cloud;
  for (int i = 0; i < 40; ++i) cloud.points.emplace_back(float(i), float(i % 3), 2.f);
  cloud.normals.assign(40, Point(0, 0, 1));
  for (Format f : {Format::kPcdBinary, Format::kPcdBinaryCompressed, Format::kPlyBinaryLE,
                   Format::kPlyBinaryBE, Format::kPcdAscii, Format::kPlyAscii}) {
    const std::string ext = f == Format::kPlyBinaryLE || f == Format::kPlyBinaryBE || f == Format::kPlyAscii ? ".ply" : ".pcd";
    const std::string bytes = EncodeCloud(cloud, f);
    for (size_t len = 1; len < bytes.size(); len += 7) {
      try {
        ParseBytes("t" + ext, bytes.substr(0, len));
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ExitCode::kDataErr) << e.what();
      }
    }
  }
}

// --- 8: corrupt binary_compressed ------------------------------------------------------------
TEST(BadInput, Case8CorruptCompressedPcd) {
  TempDir dir;
  Cloud cloud;
  for (int i = 0; i < 500; ++i) cloud.points.emplace_back(float(i % 17), float(i % 5), 0.5f);
  const std::string good = EncodeCloud(cloud, Format::kPcdBinaryCompressed);
  const size_t body = good.find("DATA binary_compressed\n") + 23;
  std::string bad = good;
  uint32_t usize = 999;
  std::memcpy(&bad[body + 4], &usize, 4);
  WriteBytes(dir / "a.pcd", bad);
  EXPECT_TRUE(Throws(Read(dir / "a.pcd"), ExitCode::kDataErr, "uncompressed size word 999"));
  bad = good;
  uint32_t csize = 1u << 30;
  std::memcpy(&bad[body], &csize, 4);
  WriteBytes(dir / "b.pcd", bad);
  EXPECT_TRUE(Throws(Read(dir / "b.pcd"), ExitCode::kDataErr, "compressed data: expected 1073741824 bytes"));
  bad = good;
  csize = 4;
  std::memcpy(&bad[body], &csize, 4);
  WriteBytes(dir / "c.pcd", bad);
  EXPECT_TRUE(Throws(Read(dir / "c.pcd"), ExitCode::kDataErr, "impossible for LZF"));
  bad = good;
  for (size_t i = body + 8; i < bad.size(); i += 3) bad[i] = char(0xE0);
  WriteBytes(dir / "d.pcd", bad);
  EXPECT_TRUE(Throws(Read(dir / "d.pcd"), ExitCode::kDataErr, "compressed data is corrupt"));
  // Random byte corruption anywhere: load or a clean 65, never a crash (run under ASan).
  SplitMix64 rng(11);
  for (int trial = 0; trial < 400; ++trial) {
    bad = good;
    for (int k = 0; k < 3; ++k) bad[body + rng.Below(bad.size() - body)] = char(rng.Next());
    try {
      ParseBytes("f.pcd", bad);
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kDataErr) << e.what();
    }
  }
}

// --- 9: TYPE/SIZE/COUNT inconsistent ---------------------------------------------------------
TEST(BadInput, Case9TypeSizeCount) {
  TempDir dir;
  auto pcd = [&](const std::string& name, const std::string& meta) {
    WriteBytes(dir / name, PcdHeader("FIELDS x y z\n" + meta + "WIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n"));
    return Read(dir / name);
  };
  EXPECT_TRUE(Throws(pcd("a.pcd", "SIZE 4 4\nTYPE F F F\n"), ExitCode::kDataErr,
                     "SIZE has 2 entries but FIELDS has 3"));
  EXPECT_TRUE(Throws(pcd("b.pcd", "SIZE 4 4 4\nTYPE F F\n"), ExitCode::kDataErr,
                     "TYPE has 2 entries but FIELDS has 3"));
  EXPECT_TRUE(Throws(pcd("c.pcd", "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1\n"), ExitCode::kDataErr,
                     "COUNT has 2 entries"));
  EXPECT_TRUE(Throws(pcd("d.pcd", "SIZE 4 2 4\nTYPE F F F\n"), ExitCode::kDataErr,
                     "field y: TYPE F needs SIZE 4 or 8, found 2"));
  EXPECT_TRUE(Throws(pcd("e.pcd", "SIZE 4 4 4\nTYPE F Q F\n"), ExitCode::kDataErr,
                     "field y: unknown TYPE 'Q'"));
  EXPECT_TRUE(Throws(pcd("f.pcd", "SIZE 4 4 3\nTYPE F F U\n"), ExitCode::kDataErr,
                     "field z: SIZE '3'"));
  EXPECT_TRUE(Throws(pcd("g.pcd", "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 0\n"), ExitCode::kDataErr,
                     "field z: COUNT '0'"));
  EXPECT_TRUE(Throws(pcd("h.pcd", "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 2 1\n"), ExitCode::kDataErr,
                     "field y has COUNT 2, expected 1"));
  EXPECT_TRUE(Throws(pcd("i.pcd", "TYPE F F F\n"), ExitCode::kDataErr, "no SIZE line"));
}

// --- 10: ASCII columns and tokens, CRLF ------------------------------------------------------
TEST(BadInput, Case10AsciiLinesAreNamed) {
  TempDir dir;
  const std::string head = PcdHeader(kXyzHeader) + "DATA ascii\n";  // data starts on line 12
  WriteBytes(dir / "a.pcd", head + "1 2 3\n4 5\n7 8 9\n");
  EXPECT_TRUE(Throws(Read(dir / "a.pcd"), ExitCode::kDataErr, "line 13: expected 3 values per point"));
  WriteBytes(dir / "b.pcd", head + "1 2 3\n4 five 6\n7 8 9\n");
  EXPECT_TRUE(Throws(Read(dir / "b.pcd"), ExitCode::kDataErr, "line 13: column 2: expected a number, found 'five'"));
  WriteBytes(dir / "a.xyz", "1 2 3\n4 5 6\n7 8\n");
  EXPECT_TRUE(Throws(Read(dir / "a.xyz"), ExitCode::kDataErr, "line 3: expected 3 columns"));
  WriteBytes(dir / "b.xyz", "1 2 3\n\n4 5 x6\n");
  EXPECT_TRUE(Throws(Read(dir / "b.xyz"), ExitCode::kDataErr, "line 3: column 3: expected a number, found 'x6'"));
  // Values beyond float range become +-inf (then counted as Inf points), underflow becomes 0.
  WriteBytes(dir / "range.xyz", "1e39 -1e39 1e-50\n1e400 2 3\n");
  FileInfo info;
  const Cloud r = ReadCloud(dir / "range.xyz", &info);
  EXPECT_TRUE(std::isinf(r.points[0].x()) && r.points[0].x() > 0);
  EXPECT_TRUE(std::isinf(r.points[0].y()) && r.points[0].y() < 0);
  EXPECT_EQ(r.points[0].z(), 0.f);
  EXPECT_TRUE(std::isinf(r.points[1].x()));
  EXPECT_EQ(info.inf_points, 2u);
  WriteBytes(dir / "c.xyz", "1 2\n");
  EXPECT_TRUE(Throws(Read(dir / "c.xyz"), ExitCode::kDataErr, "line 1: expected at least 3 numbers"));
  // CRLF line ends and trailing blanks are fine everywhere.
  std::string crlf = head;
  for (size_t p = 0; (p = crlf.find('\n', p)) != std::string::npos; p += 2) crlf.replace(p, 1, "\r\n");
  WriteBytes(dir / "crlf.pcd", crlf + "1 2 3  \r\n4 5 6\t\r\n7 8 9 \r\n\r\n");
  const Cloud c = ReadCloud(dir / "crlf.pcd");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.points[2], Point(7, 8, 9));
  WriteBytes(dir / "crlf.xyz", "# comment\r\n1,2,3 \r\n4 5 6\r\n   \r\n");
  EXPECT_EQ(ReadCloud(dir / "crlf.xyz").size(), 2u);
  WriteBytes(dir / "crlf.ply", "ply\r\nformat ascii 1.0\r\nelement vertex 1\r\nproperty float x\r\n"
                               "property float y\r\nproperty float z\r\nend_header\r\n1 2 3 \r\n");
  EXPECT_EQ(ReadCloud(dir / "crlf.ply").points.at(0), Point(1, 2, 3));
}

// --- 11: PLY header fuzz ---------------------------------------------------------------------
TEST(BadInput, Case11PlyHeader) {
  TempDir dir;
  auto ply = [&](const std::string& name, const std::string& header) {
    WriteBytes(dir / name, "ply\n" + header + "end_header\n1 2 3\n");
    return Read(dir / name);
  };
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  EXPECT_TRUE(Throws(ply("a.ply", "format ascii\nelement vertex 1\n" + xyz), ExitCode::kDataErr,
                     "header line 2: expected 'format"));
  EXPECT_TRUE(Throws(ply("a2.ply", "format ascii\nelement vertex 1\n" + xyz), ExitCode::kDataErr,
                     "(no version)"));
  EXPECT_TRUE(Throws(ply("b.ply", "element vertex 1\n" + xyz), ExitCode::kDataErr, "no format line"));
  EXPECT_TRUE(Throws(ply("c.ply", "format ascii 1.0\nelement vertex 1\nproperty float x\n"
                                  "property float y\nproperty quad z\n"),
                     ExitCode::kDataErr, "header line 6: unknown property type 'quad'"));
  EXPECT_TRUE(Throws(ply("d.ply", "format ascii 1.0\nelement vertex 1\n" + xyz +
                                      "property list uchar float extra\n"),
                     ExitCode::kDataErr, "list property extra on element vertex"));
  EXPECT_TRUE(Throws(ply("e.ply", "format ascii 1.0\nelement vertex -1\n" + xyz), ExitCode::kDataErr,
                     "element vertex: count '-1' is not an integer"));
  EXPECT_TRUE(Throws(ply("f.ply", "format ascii 1.0\nelement vertex 18446744073709551616\n" + xyz),
                     ExitCode::kDataErr, "count '18446744073709551616'"));
  EXPECT_TRUE(Throws(ply("g.ply", "format binary_little_endian 1.0\nelement vertex 18446744073709551615\n" + xyz),
                     ExitCode::kDataErr, "needs "));
  EXPECT_TRUE(Throws(ply("h.ply", "format ascii 2.0\nelement vertex 1\n" + xyz), ExitCode::kDataErr,
                     "unsupported PLY version '2.0'"));
  EXPECT_TRUE(Throws(ply("i.ply", "format ascii 1.0\nelement vertex 1\nproperty float x\n"),
                     ExitCode::kDataErr, "element vertex has no property y"));
  EXPECT_TRUE(Throws(ply("j.ply", "format ascii 1.0\nproperty float x\n"), ExitCode::kDataErr,
                     "property before any element"));
  EXPECT_TRUE(Throws(ply("k.ply", "format ascii 1.0\nelement vertex 1\n" + xyz + "blah\n"),
                     ExitCode::kDataErr, "unknown header line 'blah'"));
  WriteBytes(dir / "l.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz);
  EXPECT_TRUE(Throws(Read(dir / "l.ply"), ExitCode::kDataErr, "no end_header"));
  // Face indices are range-checked.
  WriteBytes(dir / "m.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" + xyz +
                                "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  EXPECT_TRUE(Throws(Read(dir / "m.ply"), ExitCode::kDataErr, "line 13: face 0: vertex index '7' out of range"));
  // Random header mutations never crash.
  const std::string good = "ply\nformat binary_little_endian 1.0\nelement vertex 2\n" + xyz +
                           "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  SplitMix64 rng(3);
  const std::string payload(24 + 13, '\0');
  for (int trial = 0; trial < 1000; ++trial) {
    std::string h = good;
    for (int k = 0; k < 2; ++k) h[rng.Below(h.size())] = "0123456789 -\nxyz"[rng.Below(16)];
    try {
      ParseBytes("fuzz.ply", h + payload);
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kDataErr) << e.what();
    }
  }
}

// --- 12: big-endian PLY; normals, colour, intensity ------------------------------------------
std::string BigEndianPly() {
  std::string s = "ply\nformat binary_big_endian 1.0\ncomment hand-made\nelement vertex 2\n"
                  "property double x\nproperty double y\nproperty double z\nproperty float nx\n"
                  "property float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\n"
                  "property uchar blue\nproperty float intensity\nproperty short label\n"
                  "end_header\n";
  auto be = [&](auto v) {
    char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    for (size_t i = sizeof v; i-- > 0;) s += b[i];
  };
  for (int i = 0; i < 2; ++i) {
    be(0.25 + i);
    be(-1.5);
    be(1e6 + i);
    be(0.f);
    be(i ? 1.f : 0.f);
    be(i ? 0.f : 1.f);
    s += char(200), s += char(10), s += char(i);
    be(0.75f);
    be(int16_t(-3));
  }
  return s;
}

TEST(BadInput, Case12BigEndianPlyWithExtraProperties) {
  TempDir dir;
  WriteBytes(dir / "be.ply", BigEndianPly());
  FileInfo info;
  const Cloud c = ReadCloud(dir / "be.ply", &info);
  ASSERT_EQ(c.size(), 2u);
  ASSERT_TRUE(c.has_normals());
  // z at 1e6 m: the points are stored relative to a double origin (case 18), exactly.
  EXPECT_EQ(Absolute(c, 0), Eigen::Vector3d(0.25, -1.5, 1e6));
  EXPECT_EQ(Absolute(c, 1), Eigen::Vector3d(1.25, -1.5, 1e6 + 1));
  EXPECT_EQ(c.normals[0], Point(0, 0, 1));
  EXPECT_EQ(c.normals[1], Point(0, 1, 0));
  EXPECT_EQ(info.format, "ply binary_big_endian");
  EXPECT_EQ(info.fields.size(), 11u);
  // The same in ASCII, with a skipped extra element after the vertices.
  WriteBytes(dir / "a.ply",
             "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
             "property float z\nproperty uchar red\nproperty float intensity\nproperty float nx\n"
             "property float ny\nproperty float nz\nelement range_grid 3\n"
             "property list uchar int vertex_indices\nend_header\n"
             "1 2 3 255 0.5 1 0 0\n4 5 6 0 0.25 0 0 -1\n1 0\n0\n1 1\n");
  const Cloud a = ReadCloud(dir / "a.ply", &info);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a.points[1], Point(4, 5, 6));
  EXPECT_EQ(a.normals[1], Point(0, 0, -1));
  EXPECT_EQ(info.faces, 0u);
}

// --- 26: spaces, non-ASCII, symlinks, stdin --------------------------------------------------
TEST(BadInput, Case26PathsSymlinksStdin) {
  TempDir dir;
  const Cloud c{{{1, 2, 3}, {4, 5, 6}}, {}, {}};
  for (const char* name : {"with space.pcd", "n\xC3\xBCrnberg \xE6\x9D\xB1.ply", "tab\tname.xyz"}) {
    WriteCloud(dir / name, c);
    EXPECT_EQ(ReadCloud(dir / name).points, c.points) << name;
  }
  ASSERT_EQ(::symlink((dir / "with space.pcd").c_str(), (dir / "link.pcd").c_str()), 0);
  EXPECT_EQ(ReadCloud(dir / "link.pcd").size(), 2u);
  // Writing through the link replaces its target and keeps the link.
  WriteCloud(dir / "link.pcd", Cloud{{{7, 8, 9}}, {}, {}});
  EXPECT_EQ(ReadCloud(dir / "with space.pcd").size(), 1u);
  struct stat st;
  ASSERT_EQ(::lstat((dir / "link.pcd").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  // "-" reads stdin; the format comes from the content.
  for (Format f : {Format::kPcdBinaryCompressed, Format::kPlyBinaryBE, Format::kXyz}) {
    WriteBytes(dir / "in.bin", EncodeCloud(c, f));
    const int saved = ::dup(0);
    const int fd = ::open((dir / "in.bin").c_str(), O_RDONLY);
    ASSERT_GE(fd, 0);
    ::dup2(fd, 0);
    ::close(fd);
    Cloud back;
    EXPECT_NO_THROW(back = ReadCloud("-"));
    ::dup2(saved, 0);
    ::close(saved);
    EXPECT_EQ(back.points, c.points);
  }
}

}  // namespace
}  // namespace evorec::io
