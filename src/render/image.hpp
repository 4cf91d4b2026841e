#pragma once
/// \file An 8-bit RGB image in memory, rows top to bottom, and the 2D drawing the overlay needs.
#include <cstdint>
#include <string>
#include <vector>

#include "render/settings.hpp"

namespace breaksim::render {

/// RGB8 pixels, row-major, first row at the top (as in a PNG file).
struct Image {
  int width = 0, height = 0;         ///< (unit: px)
  std::vector<std::uint8_t> pixels;  ///< size 3 * width * height

  Image() = default;
  /// A w x h image (unit: px) filled with `fill`.
  Image(int w, int h, Rgb8 fill = {});
  /// Pixel at column x, row y (0,0 = top left); no bounds check.
  Rgb8 at(int x, int y) const {
    const std::uint8_t* p = &pixels[3 * (static_cast<std::size_t>(y) * width + x)];
    return {p[0], p[1], p[2]};
  }
  /// Sets the pixel at column x, row y; no bounds check.
  void set(int x, int y, Rgb8 c) {
    std::uint8_t* p = &pixels[3 * (static_cast<std::size_t>(y) * width + x)];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  /// Fills a rectangle (unit: px, clipped to the image).
  void fill_rect(int x, int y, int w, int h, Rgb8 c);
};

/// Glyph cell of the embedded 5 x 7 font: width 5, height 7, advance 6 (unit: font pixels).
inline constexpr int kGlyphWidth = 5, kGlyphHeight = 7, kGlyphAdvance = 6;
/// Width of a one-line text at `scale` (unit: px).
inline int text_width(const std::string& s, int scale) {
  return s.empty() ? 0 : (static_cast<int>(s.size()) * kGlyphAdvance - 1) * scale;
}
/// Height of a line of text at `scale` (unit: px).
inline int text_height(int scale) { return kGlyphHeight * scale; }
/// Draws printable ASCII (32..126) with the embedded font; unknown characters as a box.
void draw_text(Image& img, int x, int y, const std::string& s, Rgb8 c, int scale);

}  // namespace breaksim::render
