#include "pipescan/core/Image.hpp"

#include <stb_easy_font.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"

namespace pipescan::core {

Image::Image(int width_px, int height_px, Rgb fill) : width(width_px), height(height_px) {
  PIPESCAN_CHECK_GT(width_px, 0);
  PIPESCAN_CHECK_GT(height_px, 0);
  rgb.resize(static_cast<std::size_t>(width) * height * 3);
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = fill[0];
    rgb[i + 1] = fill[1];
    rgb[i + 2] = fill[2];
  }
}

void Image::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
  rgb[i] = c[0];
  rgb[i + 1] = c[1];
  rgb[i + 2] = c[2];
}

Rgb Image::at(int x, int y) const {
  PIPESCAN_CHECK(x >= 0 && y >= 0 && x < width && y < height);
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

void Image::fillRect(int x0, int y0, int w, int h, Rgb c) {
  // Only the part inside the picture is visited (a huge rectangle costs nothing).
  const long long xa = std::max<long long>(x0, 0), ya = std::max<long long>(y0, 0);
  const long long xb = std::min<long long>(static_cast<long long>(x0) + w, width);
  const long long yb = std::min<long long>(static_cast<long long>(y0) + h, height);
  for (long long y = ya; y < yb; ++y)
    for (long long x = xa; x < xb; ++x) set(static_cast<int>(x), static_cast<int>(y), c);
}

void Image::drawLine(double x0, double y0, double x1, double y1, Rgb c, int thickness) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
  // A segment reaching far outside (a navigation estimate of 1e300 m once took forever here)
  // is first clipped to the picture plus a margin (Cohen-Sutherland: each end outside moves
  // onto the edge it crosses, its other coordinate from the slope, which keeps its precision
  // however far the end was); segments inside are drawn as they are.
  const double margin = thickness + 2.0, lo_x = -margin, lo_y = -margin, hi_x = width + margin,
               hi_y = height + margin;
  auto outcode = [&](double x, double y) {
    return (x < lo_x ? 1 : 0) | (x > hi_x ? 2 : 0) | (y < lo_y ? 4 : 0) | (y > hi_y ? 8 : 0);
  };
  for (int a = outcode(x0, y0), b = outcode(x1, y1); a | b;
       a = outcode(x0, y0), b = outcode(x1, y1)) {
    if (a & b) return;  // wholly on one outer side
    const int out = a ? a : b;
    double x = 0, y = 0;
    if (out & 1 || out & 2) {
      x = out & 1 ? lo_x : hi_x;
      y = y0 + (y1 - y0) * ((x - x0) / (x1 - x0));
    } else {
      y = out & 4 ? lo_y : hi_y;
      x = x0 + (x1 - x0) * ((y - y0) / (y1 - y0));
    }
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    if (out == a)
      x0 = x, y0 = y;
    else
      x1 = x, y1 = y;
  }
  // Squares stamped at unit steps along the longer axis.
  const int steps = static_cast<int>(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0))));
  const int half = thickness / 2;
  for (int i = 0; i <= steps; ++i) {
    const double f = steps > 0 ? static_cast<double>(i) / steps : 0.0;
    const int x = static_cast<int>(std::lround(x0 + f * (x1 - x0)));
    const int y = static_cast<int>(std::lround(y0 + f * (y1 - y0)));
    fillRect(x - half, y - half, thickness, thickness, c);
  }
}

void Image::drawText(int x, int y, const std::string& text, Rgb c, int scale) {
  // stb_easy_font emits quads (4 vertices of 16 bytes: x, y, z floats and a colour) and
  // silently drops those that do not fit the buffer. Its 270 bytes a character are an average:
  // an 8 or a 0 takes more, and a number's last digits lost strokes. So the buffer grows until
  // a quad more would still have fitted (then none was dropped).
  constexpr int kQuadBytes = 64;
  std::vector<char> buffer(text.size() * 270 + kQuadBytes);
  int quads = 0;
  while (true) {
    quads = stb_easy_font_print(0.0f, 0.0f, const_cast<char*>(text.c_str()), nullptr, buffer.data(),
                                static_cast<int>(buffer.size()));
    if ((quads + 1) * kQuadBytes <= static_cast<int>(buffer.size())) break;
    buffer.resize(2 * buffer.size());
  }
  for (int q = 0; q < quads; ++q) {
    const float* v0 = reinterpret_cast<const float*>(buffer.data() + q * kQuadBytes);
    const float* v2 = reinterpret_cast<const float*>(buffer.data() + q * kQuadBytes + 32);
    const int qx = static_cast<int>(v0[0]), qy = static_cast<int>(v0[1]);
    const int qw = static_cast<int>(v2[0]) - qx, qh = static_cast<int>(v2[1]) - qy;
    fillRect(x + qx * scale, y + qy * scale, qw * scale, qh * scale, c);
  }
}

std::size_t Image::distinctColors() const {
  std::set<std::uint32_t> colors;
  for (std::size_t i = 0; i < rgb.size(); i += 3)
    colors.insert((std::uint32_t{rgb[i]} << 16) | (std::uint32_t{rgb[i + 1]} << 8) | rgb[i + 2]);
  return colors.size();
}

void writePng(const Image& image, const std::filesystem::path& path) {
  PIPESCAN_CHECK_EQ(image.rgb.size(), static_cast<std::size_t>(image.width) * image.height * 3);
  // stb's own file writer ignores what fwrite and fclose return (a full disk left a truncated
  // PNG and success): encode in memory, then write it checked.
  std::string encoded;
  auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                               static_cast<std::size_t>(size));
  };
  if (!stbi_write_png_to_func(append, &encoded, image.width, image.height, 3, image.rgb.data(),
                              image.width * 3))
    throw std::runtime_error(str(path.string(), ": cannot encode PNG"));
  writeFileAtomic(path, encoded);
}

}  // namespace pipescan::core
