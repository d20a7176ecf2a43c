// PNG images through libpng: 16-bit grayscale (BOP depth images) read and written, 8-bit RGB
// written (pictures of results). Writes go through WriteFileAtomic.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace evorec::io {

/// A 16-bit single-channel image, row-major: pixel (u, v) is pixels[v * width + u].
struct Image16 {
  int width = 0;
  int height = 0;
  std::vector<uint16_t> pixels;
};

/// An 8-bit RGB image, row-major, 3 bytes per pixel (r, g, b).
struct ImageRgb {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;
};

/// The largest width or height read or written (PNG allows 2^31 - 1; a lying header must not
/// reserve gigabytes).
constexpr int kMaxPngSide = 32768;

/// Reads a 16-bit grayscale PNG. Errors: kNoInput when missing or unreadable; kDataErr (naming
/// the file) when it is not a PNG, is truncated or corrupt, or is not 16-bit grayscale (the
/// message says what it is).
Image16 ReadPng16(const std::string& path);
/// Encodes `image` as a 16-bit grayscale PNG (in memory); Error kSoftware on a malformed image.
std::string EncodePng16(const Image16& image);
/// Encodes `image` as an 8-bit RGB PNG (in memory); Error kSoftware on a malformed image.
std::string EncodePngRgb(const ImageRgb& image);
/// EncodePng16 / EncodePngRgb, then WriteFileAtomic(path, ..., overwrite, inputs).
void WritePng16(const std::string& path, const Image16& image, bool overwrite = true,
                const std::vector<std::string>& inputs = {});
void WritePngRgb(const std::string& path, const ImageRgb& image, bool overwrite = true,
                 const std::vector<std::string>& inputs = {});

}  // namespace evorec::io
