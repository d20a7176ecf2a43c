// Silent misreads refused or reported (issue 19 case 37): XYZ decimal commas, an ASCII STL cut
// inside a facet, FIELDS naming a field twice are 65; a PCD cut after its last number or with
// bytes after its binary payload reads intact data with a warning.
#include <gtest/gtest.h>

#include "io/cloud_io.h"
#include "io_test_util.h"

namespace evorec::io {
namespace {
using testing::Throws;

Cloud Three() { return Cloud{{{0.5f, 0.1f, 0.2f}, {0.25f, 1.5f, 2.f}, {3.f, 4.f, 5.5f}}, {}, {}}; }

bool HasWarning(const FileContents& c, const std::string& phrase) {
  for (const std::string& w : c.info.warnings)
    if (w.find(phrase) != std::string::npos) return true;
  return false;
}

TEST(ReaderEdges, XyzDecimalCommasAre65NamingTheLine) {
  EXPECT_TRUE(Throws([] { ParseBytes("c.xyz", "# comment\n0,5 0,1 0,2\n"); }, ExitCode::kDataErr,
                     "line 2: '0,5' has a decimal comma"));
  EXPECT_TRUE(Throws([] { ParseBytes("c.xyz", "0.5 0.1 0.2\n1,5 2 3\n"); }, ExitCode::kDataErr,
                     "line 2"));
  // Commas as column separators still work, with or without blanks.
  for (const std::string text : {"1,2,3\n4,5,6\n7,8,9\n", "1, 2, 3\n4, 5, 6\n7, 8, 9\n"}) {
    const FileContents c = ParseBytes("c.xyz", text);
    ASSERT_EQ(c.cloud.size(), 3u) << text;
    EXPECT_FLOAT_EQ(c.cloud.points[1].y(), 5.f);
  }
}

TEST(ReaderEdges, AsciiStlEndingInsideAFacetIs65) {
  Mesh m{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 2}, {0, 1, 3}}, {}};
  std::string text;
  {
    testing::TempDir dir;
    WriteMesh(dir / "m.stl", m, Format::kStlAscii);
    text = testing::Slurp(dir / "m.stl");
  }
  EXPECT_EQ(ParseBytes("m.stl", text).faces.size(), 2u);
  const size_t last_facet = text.rfind("facet normal");
  for (const char* cut_at : {"vertex", "endloop", "endfacet"}) {
    const size_t at = text.find(cut_at, last_facet);
    ASSERT_NE(at, std::string::npos);
    EXPECT_TRUE(Throws([&] { ParseBytes("m.stl", text.substr(0, at)); }, ExitCode::kDataErr,
                       "ends inside a facet"))
        << cut_at;
  }
}

TEST(ReaderEdges, PcdFieldsNamingOneFieldTwiceIs65) {
  const std::string pcd =
      "VERSION .7\nFIELDS x x y z\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 1\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3 4\n";
  EXPECT_TRUE(Throws([&] { ParseBytes("d.pcd", pcd); }, ExitCode::kDataErr,
                     "line 2: FIELDS names 'x' twice"));
}

TEST(ReaderEdges, AsciiPcdCutInsideItsLastNumberWarns) {
  const std::string whole = EncodeCloud(Three(), Format::kPcdAscii);
  EXPECT_TRUE(ParseBytes("a.pcd", whole).info.warnings.empty());
  // "5.5\n" cut to "5.": every line is there, the value changed; only the newline tells.
  const std::string cut = whole.substr(0, whole.rfind('5'));
  const FileContents c = ParseBytes("a.pcd", cut);
  EXPECT_TRUE(HasWarning(c, "may be cut inside its last number"));
}

TEST(ReaderEdges, BytesAfterABinaryPcdPayloadWarn) {
  const std::string whole = EncodeCloud(Three(), Format::kPcdBinary);
  EXPECT_TRUE(ParseBytes("b.pcd", whole).info.warnings.empty());
  EXPECT_TRUE(ParseBytes("b.pcd", whole + "\n").info.warnings.empty());  // a newline is common
  const FileContents c = ParseBytes("b.pcd", whole + "garbage!");
  ASSERT_EQ(c.cloud.size(), 3u);
  EXPECT_FLOAT_EQ(c.cloud.points[2].z(), 5.5f);  // the data itself is intact
  EXPECT_TRUE(HasWarning(c, "8 bytes after the binary payload"));
}

}  // namespace
}  // namespace evorec::io
