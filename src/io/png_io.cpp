// libpng reports errors by longjmp to the last setjmp: every function here that calls libpng keeps
// only trivially destructible locals between its setjmp and the libpng calls, and the C++ objects
// it fills (vectors, strings) live in its caller, so no destructor is ever skipped.
#include "io/png_io.h"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/io_util.h"

namespace evorec::io {
namespace {

struct PngIo {
  const unsigned char* data = nullptr;  // reading: the file's bytes
  size_t size = 0;
  size_t pos = 0;
  std::string* out = nullptr;  // writing: the encoded bytes
  char message[200] = "";
};

void OnError(png_structp png, png_const_charp msg) {
  auto* io = static_cast<PngIo*>(png_get_error_ptr(png));
  std::snprintf(io->message, sizeof(io->message), "%s", msg);
  png_longjmp(png, 1);
}

void OnWarning(png_structp, png_const_charp) {}  // benign chunk complaints (e.g. iCCP) are not ours

void OnRead(png_structp png, png_bytep dst, png_size_t n) {
  auto* io = static_cast<PngIo*>(png_get_io_ptr(png));
  if (n > io->size - io->pos) {
    png_error(png, "the file ends inside the image data (truncated)");
  }
  std::memcpy(dst, io->data + io->pos, n);
  io->pos += n;
}

void OnWrite(png_structp png, png_bytep src, png_size_t n) {
  auto* io = static_cast<PngIo*>(png_get_io_ptr(png));
  try {
    io->out->append(reinterpret_cast<const char*>(src), n);
  } catch (...) {
    png_error(png, "out of memory while encoding");
  }
}

void OnFlush(png_structp) {}

const char* ColourName(int colour_type) {
  switch (colour_type) {
    case PNG_COLOR_TYPE_GRAY:
      return "grayscale";
    case PNG_COLOR_TYPE_GRAY_ALPHA:
      return "grayscale+alpha";
    case PNG_COLOR_TYPE_PALETTE:
      return "palette";
    case PNG_COLOR_TYPE_RGB:
      return "RGB";
    case PNG_COLOR_TYPE_RGB_ALPHA:
      return "RGBA";
    default:
      return "unknown colour type";
  }
}

// Decodes a 16-bit grayscale PNG into `image` (`rows` holds its row pointers); false with
// io->message set on any problem.
bool Decode16(PngIo* io, Image16* image, std::vector<png_bytep>* rows) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, io, OnError, OnWarning);
  if (png == nullptr) {
    std::snprintf(io->message, sizeof(io->message), "libpng could not start");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, info != nullptr ? &info : nullptr, nullptr);
    return false;
  }
  png_set_read_fn(png, io, OnRead);
  png_set_user_limits(png, kMaxPngSide, kMaxPngSide);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info);
  const png_uint_32 h = png_get_image_height(png, info);
  const int depth = png_get_bit_depth(png, info);
  const int colour = png_get_color_type(png, info);
  if (depth != 16 || colour != PNG_COLOR_TYPE_GRAY) {
    std::snprintf(io->message, sizeof(io->message),
                  "expected a 16-bit grayscale PNG, found %d-bit %s", depth, ColourName(colour));
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  // zlib inflates at most ~1032:1, so a header claiming more pixels than the file can hold is a
  // lie: refuse before reserving its memory.
  const double bytes = 2.0 * w * h;
  if (bytes > 1100.0 * static_cast<double>(io->size) + 65536.0) {
    std::snprintf(io->message, sizeof(io->message),
                  "the header claims %ux%u pixels (%s), more than a file of %s can hold", w, h,
                  detail::HumanBytes(bytes).c_str(),
                  detail::HumanBytes(static_cast<double>(io->size)).c_str());
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_swap(png);  // PNG stores 16-bit samples big-endian
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  image->width = static_cast<int>(w);
  image->height = static_cast<int>(h);
  image->pixels.assign(static_cast<size_t>(w) * h, 0);
  rows->resize(h);
  for (png_uint_32 v = 0; v < h; ++v) {
    (*rows)[v] = reinterpret_cast<png_bytep>(image->pixels.data() + static_cast<size_t>(v) * w);
  }
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

// Encodes `rows` (h rows of w pixels) with the given depth and colour into io->out.
bool Encode(PngIo* io, int w, int h, int depth, int colour, png_bytep* rows) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, io, OnError, OnWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info != nullptr ? &info : nullptr);
    return false;
  }
  png_set_write_fn(png, io, OnWrite, OnFlush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), depth, colour,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (depth == 16) png_set_swap(png);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

void CheckShape(int width, int height, size_t values, size_t per_pixel, const char* what) {
  if (width <= 0 || height <= 0 || width > kMaxPngSide || height > kMaxPngSide ||
      values != static_cast<size_t>(width) * height * per_pixel) {
    Fail(ExitCode::kSoftware, std::string("cannot encode a ") + what + " PNG of " +
                                  std::to_string(width) + "x" + std::to_string(height) + " from " +
                                  std::to_string(values) + " values");
  }
}

std::string EncodeOrFail(PngIo* io, int w, int h, int depth, int colour, png_bytep* rows) {
  std::string out;
  io->out = &out;
  if (!Encode(io, w, h, depth, colour, rows)) {
    Fail(ExitCode::kSoftware, std::string("PNG encoding failed: ") + io->message);
  }
  return out;
}

}  // namespace

Image16 ReadPng16(const std::string& path) {
  const std::string data = ReadFile(path);
  if (data.empty()) detail::DataError(path, "empty file; expected a 16-bit grayscale PNG");
  if (data.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(data.data()), 0, 8) != 0) {
    const std::string what = detail::Sniff(data);
    detail::DataError(path, "not a PNG file (" + (what.empty() ? "unknown content" : what) +
                                "); expected a 16-bit grayscale PNG");
  }
  PngIo io;
  io.data = reinterpret_cast<const unsigned char*>(data.data());
  io.size = data.size();
  Image16 image;
  std::vector<png_bytep> rows;
  if (!Decode16(&io, &image, &rows)) detail::DataError(path, io.message);
  return image;
}

std::string EncodePng16(const Image16& image) {
  CheckShape(image.width, image.height, image.pixels.size(), 1, "16-bit grayscale");
  std::vector<png_bytep> rows(image.height);
  for (int v = 0; v < image.height; ++v) {
    // libpng only reads the rows when writing; the cast drops const for its C signature.
    rows[v] = reinterpret_cast<png_bytep>(
        const_cast<uint16_t*>(image.pixels.data() + static_cast<size_t>(v) * image.width));
  }
  PngIo io;
  return EncodeOrFail(&io, image.width, image.height, 16, PNG_COLOR_TYPE_GRAY, rows.data());
}

std::string EncodePngRgb(const ImageRgb& image) {
  CheckShape(image.width, image.height, image.rgb.size(), 3, "RGB");
  std::vector<png_bytep> rows(image.height);
  for (int v = 0; v < image.height; ++v) {
    rows[v] = const_cast<png_bytep>(image.rgb.data() + static_cast<size_t>(v) * image.width * 3);
  }
  PngIo io;
  return EncodeOrFail(&io, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, rows.data());
}

void WritePng16(const std::string& path, const Image16& image, bool overwrite,
                const std::vector<std::string>& inputs) {
  WriteFileAtomic(path, EncodePng16(image), overwrite, inputs);
}

void WritePngRgb(const std::string& path, const ImageRgb& image, bool overwrite,
                 const std::vector<std::string>& inputs) {
  WriteFileAtomic(path, EncodePngRgb(image), overwrite, inputs);
}

}  // namespace evorec::io
