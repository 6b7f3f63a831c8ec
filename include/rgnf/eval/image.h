#pragma once
/// \file image.h
/// 8-bit RGBA images for the renderer and the benchmark's contact sheets: PNG files (libpng),
/// blitting, tiling, and captions in a built-in 5x7 pixel font (so no font files are needed).

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace rgnf {

using Rgba8 = std::array<std::uint8_t, 4>;

/// width by height pixels, row-major, top row first, 4 bytes (R, G, B, A) per pixel.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;

  Image() = default;
  /// \throw InvalidInputError for sizes outside [1, 32768] or over 2^30 pixels.
  Image(int w, int h, Rgba8 fill = {255, 255, 255, 255});
  std::uint8_t* pixel(int x, int y) { return rgba.data() + 4 * (static_cast<size_t>(y) * width + x); }
  const std::uint8_t* pixel(int x, int y) const { return rgba.data() + 4 * (static_cast<size_t>(y) * width + x); }
};

/// Writes `image` as an 8-bit RGBA PNG (atomically: a temporary file renamed over `path`).
/// \throw IoError when the file cannot be written, InvalidInputError for an empty image.
void write_png(const std::string& path, const Image& image);

/// Reads any PNG libpng can decode, converted to 8-bit RGBA.
/// \throw IoError when the file cannot be opened, FormatError when it is not a valid PNG.
Image read_png(const std::string& path);

/// Copies `src` into `dst` with its top-left corner at (x, y), clipped to `dst`; alpha-blends
/// when `blend` is set, otherwise overwrites.
void blit(Image& dst, const Image& src, int x, int y, bool blend = false);

/// Fills the rectangle [x, x+w) x [y, y+h) (clipped).
void fill_rect(Image& image, int x, int y, int w, int h, Rgba8 color);

/// Draws `text` with its top-left corner at (x, y), each font pixel `scale` by `scale` image pixels.
/// Letters are drawn in capitals; characters outside the font are drawn as '?'.
void draw_text(Image& image, int x, int y, std::string_view text, int scale, Rgba8 color);

/// Width and height in pixels that draw_text() needs for `text` at `scale` (one line).
int text_width(std::string_view text, int scale);
int text_height(int scale);

/// Tiles images (all the same size) row by row, `columns` per row, `gap` pixels apart, on `background`.
/// \throw InvalidInputError for no tiles, differing sizes or columns < 1.
Image tile_images(const std::vector<Image>& tiles, int columns, int gap, Rgba8 background = {255, 255, 255, 255});

}  // namespace rgnf
