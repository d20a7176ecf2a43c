#include "render/text.h"

#include <cstdlib>
#include <fstream>

#ifdef EVOREC_HAVE_FREETYPE
#include <ft2build.h>
#include FT_FREETYPE_H
#endif

namespace evorec::render {
namespace {

// Code points of UTF-8 text; control characters (a model name may hold a newline or NUL) and
// malformed sequences become '?'.
std::vector<uint32_t> CodePoints(const std::string& s) {
  std::vector<uint32_t> out;
  for (size_t i = 0; i < s.size();) {
    const auto c = uint8_t(s[i]);
    int extra = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
    uint32_t cp = extra == 0 ? c : extra == 1 ? (c & 0x1f) : extra == 2 ? (c & 0x0f) : (c & 0x07);
    bool ok = extra >= 0 && i + size_t(extra) < s.size() + (extra == 0 ? 1 : 0);
    for (int k = 1; ok && k <= extra; ++k) {
      const auto d = uint8_t(s[i + size_t(k)]);
      ok = (d >> 6) == 2;
      cp = (cp << 6) | (d & 0x3f);
    }
    if (!ok || cp < 0x20 || cp == 0x7f) cp = '?';
    out.push_back(cp);
    i += ok ? size_t(extra) + 1 : 1;
  }
  return out;
}

}  // namespace

std::vector<std::string> FontCandidates() {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("EVOREC_FONT"); env && *env) return {env};
  for (const char* p : {"/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf",
                        "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                        "/usr/share/fonts/truetype/liberation/LiberationSans-Bold.ttf",
                        "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf"})
    paths.emplace_back(p);
  return paths;
}

#ifdef EVOREC_HAVE_FREETYPE

struct Font::Impl {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  std::string path;
  ~Impl() {
    if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }
};

std::unique_ptr<Font> Font::Open(int pixel_size, std::string* why) {
  auto impl = std::make_unique<Impl>();
  if (FT_Init_FreeType(&impl->library) != 0) {
    *why = "FreeType did not initialise";
    return nullptr;
  }
  std::string tried;
  for (const std::string& path : FontCandidates()) {
    if (!std::ifstream(path).good()) {
      tried += (tried.empty() ? "" : ", ") + path;
      continue;
    }
    FT_Face face = nullptr;
    if (FT_New_Face(impl->library, path.c_str(), 0, &face) == 0) {
      if (FT_Set_Pixel_Sizes(face, 0, FT_UInt(pixel_size)) == 0) {
        impl->face = face;
        impl->path = path;
        return std::unique_ptr<Font>(new Font(std::move(impl)));
      }
      FT_Done_Face(face);
    }
    tried += (tried.empty() ? "" : ", ") + path + " (not a usable font)";
  }
  *why = "no font found (tried " + tried + "; install fonts-dejavu-core or set EVOREC_FONT)";
  return nullptr;
}

int Font::ascent() const { return int(impl_->face->size->metrics.ascender >> 6); }
int Font::descent() const { return int(-impl_->face->size->metrics.descender >> 6); }

int Font::Width(const std::string& text) const {
  int w = 0;
  for (uint32_t cp : CodePoints(text))
    if (FT_Load_Char(impl_->face, cp, FT_LOAD_DEFAULT) == 0)
      w += int(impl_->face->glyph->advance.x >> 6);
  return w;
}

void Font::Draw(const std::string& text, int x, int baseline, Rgb colour, Frame* frame) const {
  for (uint32_t cp : CodePoints(text)) {
    if (FT_Load_Char(impl_->face, cp, FT_LOAD_RENDER) != 0) continue;
    const FT_GlyphSlot g = impl_->face->glyph;
    const FT_Bitmap& bm = g->bitmap;
    for (unsigned r = 0; r < bm.rows; ++r) {
      const int row = baseline - g->bitmap_top + int(r);
      if (row < 0 || row >= frame->height) continue;
      for (unsigned c = 0; c < bm.width; ++c) {
        const int col = x + g->bitmap_left + int(c);
        if (col < 0 || col >= frame->width) continue;
        const int a = bm.buffer[int(r) * bm.pitch + int(c)];
        Rgb& px = frame->colour[size_t(row) * size_t(frame->width) + size_t(col)];
        auto mix = [a](uint8_t under, uint8_t over) {
          return uint8_t((over * a + under * (255 - a)) / 255);
        };
        px = {mix(px.r, colour.r), mix(px.g, colour.g), mix(px.b, colour.b)};
      }
    }
    x += int(g->advance.x >> 6);
  }
}

#else

struct Font::Impl {
  std::string path;
};

std::unique_ptr<Font> Font::Open(int, std::string* why) {
  *why = "evorec was built without FreeType (install libfreetype-dev and rebuild)";
  return nullptr;
}
int Font::ascent() const { return 0; }
int Font::descent() const { return 0; }
int Font::Width(const std::string&) const { return 0; }
void Font::Draw(const std::string&, int, int, Rgb, Frame*) const {}

#endif

Font::Font(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Font::~Font() = default;
const std::string& Font::path() const { return impl_->path; }

}  // namespace evorec::render
