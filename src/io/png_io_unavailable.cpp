// png_io for builds without libpng (CMake found no PNG headers): every call fails with 69
// naming the missing library, as a backend the build lacks does.
#include "core/error.h"
#include "io/png_io.h"

namespace evorec::io {
namespace {
[[noreturn]] void NoLibpng(const std::string& what) {
  Fail(ExitCode::kUnavailable, what +
                                   ": PNG images need libpng, which this build lacks; hint: "
                                   "install libpng-dev and rebuild");
}
}  // namespace

Image16 ReadPng16(const std::string& path) { NoLibpng(path); }
std::string EncodePng16(const Image16&) { NoLibpng("16-bit PNG"); }
std::string EncodePngRgb(const ImageRgb&) { NoLibpng("RGB PNG"); }
void WritePng16(const std::string& path, const Image16&, bool, const std::vector<std::string>&) {
  NoLibpng(path);
}
void WritePngRgb(const std::string& path, const ImageRgb&, bool, const std::vector<std::string>&) {
  NoLibpng(path);
}

}  // namespace evorec::io
