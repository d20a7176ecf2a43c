// Text on a rendered frame through FreeType (Debian's libfreetype) with a system TrueType font
// (fonts-dejavu-core); without either, Font::Open says why and callers draw no text.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "render/raster.h"

namespace evorec::render {

/// The font files tried, in order: $EVOREC_FONT alone when set, else DejaVu Sans (Bold, then
/// Book) and Liberation Sans at their Debian paths.
std::vector<std::string> FontCandidates();

class Font {
 public:
  /// The first candidate that loads, at `pixel_size` pixels per em; nullptr with `*why` set when
  /// FreeType was not found at build time or no candidate loads.
  static std::unique_ptr<Font> Open(int pixel_size, std::string* why);
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  const std::string& path() const;
  int ascent() const;   ///< pixels above the baseline
  int descent() const;  ///< pixels below it
  /// Advance width of the text (UTF-8; control characters and invalid bytes are drawn as '?').
  int Width(const std::string& text) const;
  /// Draws `text` with its baseline at row `baseline`, starting at column `x`, blending by the
  /// glyphs' coverage; pixels outside the frame are skipped.
  void Draw(const std::string& text, int x, int baseline, Rgb colour, Frame* frame) const;

 private:
  struct Impl;
  explicit Font(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace evorec::render
