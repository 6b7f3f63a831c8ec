#include "rgnf/eval/image.h"

#include <png.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "eval/font5x7.h"
#include "rgnf/errors.h"
#include "rgnf/io/atomic_file.h"

namespace rgnf {
namespace {

const detail::Glyph5x7& glyph(char c) {
  const char up = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (const auto& g : detail::kFont5x7)
    if (g.c == up) return g;
  for (const auto& g : detail::kFont5x7)
    if (g.c == '?') return g;
  return detail::kFont5x7[0];
}

constexpr int kAdvance = 6;  // 5 columns of ink + 1 of space
constexpr int kRows = 7;

}  // namespace

Image::Image(int w, int h, Rgba8 fill) : width(w), height(h) {
  if (w < 1 || h < 1 || w > 32768 || h > 32768 || static_cast<long long>(w) * h > (1ll << 30))
    throw InvalidInputError("Image: size " + std::to_string(w) + "x" + std::to_string(h) + " is out of range");
  rgba.resize(static_cast<size_t>(w) * static_cast<size_t>(h) * 4);
  for (size_t i = 0; i < rgba.size(); i += 4) std::memcpy(&rgba[i], fill.data(), 4);
}

void write_png(const std::string& path, const Image& image) {
  if (image.width < 1 || image.height < 1 || image.rgba.size() != static_cast<size_t>(image.width) * image.height * 4)
    throw InvalidInputError("write_png: " + path + ": empty or inconsistent image");
  png_image png;
  std::memset(&png, 0, sizeof(png));
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGBA;
  AtomicOutputFile out(path);
  if (!png_image_write_to_stdio(&png, out.stream(), 0, image.rgba.data(), 0, nullptr)) {
    const std::string why = png.message;
    png_image_free(&png);
    throw IoError("write_png: cannot write " + path + ": " + why, path);
  }
  out.commit();
}

Image read_png(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) throw IoError("read_png: cannot open " + path + ": " + std::strerror(errno), path);
  png_image png;
  std::memset(&png, 0, sizeof(png));
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_stdio(&png, file)) {
    const std::string why = png.message;
    std::fclose(file);
    throw FormatError("read_png: " + path + ": " + why, path);
  }
  png.format = PNG_FORMAT_RGBA;
  if (png.width < 1 || png.height < 1 || png.width > 32768 || png.height > 32768) {
    png_image_free(&png);
    std::fclose(file);
    throw FormatError("read_png: " + path + ": image size out of range", path);
  }
  Image image(static_cast<int>(png.width), static_cast<int>(png.height));
  const bool ok = png_image_finish_read(&png, nullptr, image.rgba.data(), 0, nullptr) != 0;
  const std::string why = png.message;
  png_image_free(&png);
  std::fclose(file);
  if (!ok) throw FormatError("read_png: " + path + ": " + why, path);
  return image;
}

void blit(Image& dst, const Image& src, int x, int y, bool blend) {
  for (int sy = 0; sy < src.height; ++sy) {
    const int dy = y + sy;
    if (dy < 0 || dy >= dst.height) continue;
    for (int sx = 0; sx < src.width; ++sx) {
      const int dx = x + sx;
      if (dx < 0 || dx >= dst.width) continue;
      const std::uint8_t* s = src.pixel(sx, sy);
      std::uint8_t* d = dst.pixel(dx, dy);
      if (!blend) {
        std::memcpy(d, s, 4);
        continue;
      }
      const int a = s[3];
      for (int k = 0; k < 3; ++k) d[k] = static_cast<std::uint8_t>((s[k] * a + d[k] * (255 - a) + 127) / 255);
      d[3] = static_cast<std::uint8_t>(std::max<int>(d[3], a));
    }
  }
}

void fill_rect(Image& image, int x, int y, int w, int h, Rgba8 color) {
  for (int yy = std::max(0, y); yy < std::min(image.height, y + h); ++yy)
    for (int xx = std::max(0, x); xx < std::min(image.width, x + w); ++xx) std::memcpy(image.pixel(xx, yy), color.data(), 4);
}

void draw_text(Image& image, int x, int y, std::string_view text, int scale, Rgba8 color) {
  scale = std::max(1, scale);
  int pen = x;
  for (const char c : text) {
    const auto& g = glyph(c);
    for (int row = 0; row < kRows; ++row)
      for (int col = 0; col < 5; ++col)
        if (g.rows[row][col] == '#') fill_rect(image, pen + col * scale, y + row * scale, scale, scale, color);
    pen += kAdvance * scale;
  }
}

int text_width(std::string_view text, int scale) {
  return text.empty() ? 0 : (static_cast<int>(text.size()) * kAdvance - 1) * std::max(1, scale);
}

int text_height(int scale) { return kRows * std::max(1, scale); }

Image tile_images(const std::vector<Image>& tiles, int columns, int gap, Rgba8 background) {
  if (tiles.empty()) throw InvalidInputError("tile_images: no tiles");
  if (columns < 1) throw InvalidInputError("tile_images: columns must be >= 1");
  const int w = tiles[0].width, h = tiles[0].height;
  for (const auto& t : tiles)
    if (t.width != w || t.height != h) throw InvalidInputError("tile_images: tiles differ in size");
  const int n = static_cast<int>(tiles.size());
  const int cols = std::min(columns, n), rows = (n + cols - 1) / cols;
  Image sheet(cols * w + (cols + 1) * gap, rows * h + (rows + 1) * gap, background);
  for (int i = 0; i < n; ++i) blit(sheet, tiles[static_cast<size_t>(i)], gap + (i % cols) * (w + gap), gap + (i / cols) * (h + gap));
  return sheet;
}

}  // namespace rgnf
