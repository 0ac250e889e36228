#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace pipescan::core {

using Rgb = std::array<std::uint8_t, 3>;

/// An 8-bit RGB raster, row-major from the top-left corner.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3 bytes

  Image() = default;
  Image(int width_px, int height_px, Rgb fill = {255, 255, 255});

  void set(int x, int y, Rgb c);
  Rgb at(int x, int y) const;
  /// Filled axis-aligned rectangle, clipped to the image.
  void fillRect(int x0, int y0, int w, int h, Rgb c);
  /// Straight line of `thickness` pixels from (x0, y0) to (x1, y1), clipped to the image.
  void drawLine(double x0, double y0, double x1, double y1, Rgb c, int thickness = 1);
  /// Text in a small bitmap font (stb_easy_font), `scale` pixels per font unit.
  void drawText(int x, int y, const std::string& text, Rgb c, int scale = 2);
  /// Number of distinct colours (for tests and sanity checks).
  std::size_t distinctColors() const;
};

/// Writes a PNG atomically (temporary file, then rename).
void writePng(const Image& image, const std::filesystem::path& path);

}  // namespace pipescan::core
