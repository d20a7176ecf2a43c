// ReadPng16 / WritePng16 / WritePngRgb: round trips through libpng, and the errors on PNGs that
// are not 16-bit grayscale, truncated, or claim more pixels than they hold.
#include "io/png_io.h"

#include <gtest/gtest.h>
#include <png.h>
#include <zlib.h>

#include "io_test_util.h"

namespace evorec::io {
namespace {
using testing::Slurp;
using testing::TempDir;
using testing::Throws;
using testing::WriteBytes;

Image16 GradientDepth(int w, int h) {
  Image16 im;
  im.width = w;
  im.height = h;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u)
      im.pixels.push_back(static_cast<uint16_t>((u * 977 + v * 31337) & 0xFFFF));
  }
  im.pixels.front() = 0;
  im.pixels.back() = 65535;
  return im;
}

TEST(PngIo, Gray16RoundTripsEveryValue) {
  TempDir dir;
  const Image16 im = GradientDepth(37, 11);  // odd sizes: no row padding assumed
  WritePng16(dir / "d.png", im);
  const Image16 back = ReadPng16(dir / "d.png");
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 11);
  EXPECT_EQ(back.pixels, im.pixels);
  // A second write replaces the file; overwrite=false refuses it.
  EXPECT_TRUE(Throws([&] { WritePng16(dir / "d.png", im, false); }, ExitCode::kCantCreate, ""));
}

TEST(PngIo, Gray16ReadsTheSameInAnotherDecoder) {
  // libpng's simplified API (which treats 16-bit files as linear) sees the same samples: the
  // byte order on disk is PNG's big-endian.
  Image16 im;
  im.width = 2;
  im.height = 1;
  im.pixels = {0x0102, 0xA0B0};
  const std::string bytes = EncodePng16(im);
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_memory(&img, bytes.data(), bytes.size())) << img.message;
  EXPECT_EQ(img.width, 2u);
  EXPECT_EQ(img.format, PNG_FORMAT_LINEAR_Y);  // 16-bit grayscale, nothing else
  std::vector<uint16_t> back(2);
  ASSERT_TRUE(png_image_finish_read(&img, nullptr, back.data(), 0, nullptr)) << img.message;
  EXPECT_EQ(back, im.pixels);
  png_image_free(&img);
}

TEST(PngIo, RgbWritesWhatLibpngReadsBack) {
  TempDir dir;
  ImageRgb im;
  im.width = 5;
  im.height = 3;
  for (int i = 0; i < 15; ++i) {
    im.rgb.insert(im.rgb.end(), {static_cast<uint8_t>(i * 17), static_cast<uint8_t>(255 - i),
                                 static_cast<uint8_t>(i % 2 ? 0 : 200)});
  }
  WritePngRgb(dir / "c.png", im);
  const std::string bytes = Slurp(dir / "c.png");
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_memory(&img, bytes.data(), bytes.size())) << img.message;
  EXPECT_EQ(img.width, 5u);
  EXPECT_EQ(img.height, 3u);
  EXPECT_EQ(img.format, PNG_FORMAT_RGB);
  std::vector<uint8_t> back(PNG_IMAGE_SIZE(img));
  ASSERT_TRUE(png_image_finish_read(&img, nullptr, back.data(), 0, nullptr)) << img.message;
  EXPECT_EQ(back, im.rgb);
  // ReadPng16 says what it found instead of misreading it.
  EXPECT_TRUE(Throws([&] { ReadPng16(dir / "c.png"); }, ExitCode::kDataErr,
                     "expected a 16-bit grayscale PNG, found 8-bit RGB"));
}

TEST(PngIo, MalformedImagesAreNotEncoded) {
  Image16 im;
  im.width = 3;
  im.height = 2;
  im.pixels.resize(5);
  EXPECT_TRUE(Throws([&] { EncodePng16(im); }, ExitCode::kSoftware, "3x2 from 5 values"));
  ImageRgb empty;
  EXPECT_TRUE(Throws([&] { EncodePngRgb(empty); }, ExitCode::kSoftware, "0x0"));
}

TEST(PngIo, BadFilesGiveDataErrors) {
  TempDir dir;
  EXPECT_TRUE(Throws([&] { ReadPng16(dir / "missing.png"); }, ExitCode::kNoInput, ""));
  WriteBytes(dir / "empty.png", "");
  EXPECT_TRUE(Throws([&] { ReadPng16(dir / "empty.png"); }, ExitCode::kDataErr, "empty file"));
  WriteBytes(dir / "ply.png", "ply\nformat ascii 1.0\nend_header\n");
  EXPECT_TRUE(Throws([&] { ReadPng16(dir / "ply.png"); }, ExitCode::kDataErr,
                     "not a PNG file (a PLY file)"));
  const std::string good = EncodePng16(GradientDepth(64, 64));
  WriteBytes(dir / "cut.png", good.substr(0, good.size() / 2));
  EXPECT_TRUE(Throws([&] { ReadPng16(dir / "cut.png"); }, ExitCode::kDataErr, "cut.png"));
}

TEST(PngIo, HeaderClaimingTooManyPixelsIsRefusedBeforeAllocating) {
  // IHDR is the first chunk: length(4) "IHDR"(4) width(4) height(4) ... crc(4) at offset 8.
  Image16 im;
  im.width = 1;
  im.height = 1;
  im.pixels = {7};
  std::string bytes = EncodePng16(im);
  const unsigned char side[4] = {0x00, 0x00, 0x75, 0x30};  // 30000
  bytes.replace(16, 4, reinterpret_cast<const char*>(side), 4);
  bytes.replace(20, 4, reinterpret_cast<const char*>(side), 4);
  const uLong crc = crc32(0, reinterpret_cast<const Bytef*>(bytes.data() + 12), 17);
  for (int i = 0; i < 4; ++i) bytes[29 + i] = static_cast<char>((crc >> (24 - 8 * i)) & 0xFF);
  TempDir dir;
  WriteBytes(dir / "liar.png", bytes);
  EXPECT_TRUE(Throws([&] { ReadPng16(dir / "liar.png"); }, ExitCode::kDataErr,
                     "claims 30000x30000 pixels"));
}

}  // namespace
}  // namespace evorec::io
