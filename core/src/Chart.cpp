#include "pipescan/core/Chart.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipescan/core/Format.hpp"

namespace pipescan::core {
namespace {

constexpr Rgb kInk{40, 40, 40};
constexpr Rgb kGrid{220, 224, 230};
constexpr int kLeft = 80, kRight = 300, kTop = 60, kBottom = 80;

// Eleven horizontal grid lines with their values; returns the y of a value.
struct YAxis {
  double min, max;
  int top, height;
  double at(double v) const {
    const double t = max > min ? (v - min) / (max - min) : 0.5;
    return top + (1.0 - std::clamp(t, 0.0, 1.0)) * height;
  }
};

void drawYAxis(Image& image, const YAxis& y, int left, int width, const std::string& label) {
  for (int k = 0; k <= 10; ++k) {
    const double v = y.min + (y.max - y.min) * k / 10.0;
    const double py = y.at(v);
    image.drawLine(left, py, left + width, py, kGrid);
    image.drawText(left - 60, static_cast<int>(py) - 7, fixed(v, y.max - y.min < 5 ? 2 : 0), kInk,
                   2);
  }
  image.drawLine(left, y.top, left, y.top + y.height, kInk);
  image.drawLine(left, y.top + y.height, left + width, y.top + y.height, kInk);
  image.drawText(8, y.top - 28, label, kInk, 2);
}

void drawLegend(Image& image, const std::vector<std::string>& names,
                const std::vector<Rgb>& colours, int x, int y) {
  for (std::size_t k = 0; k < names.size(); ++k) {
    const int row = y + static_cast<int>(k) * 24;
    image.fillRect(x, row, 14, 14, colours[k % colours.size()]);
    image.drawText(x + 22, row, names[k], kInk, 2);
  }
}

}  // namespace

Image renderLineChart(const LineChart& chart) {
  const int width = 980, height = 560;
  const int plot_w = width - kLeft - kRight, plot_h = height - kTop - kBottom;
  Image image(width, height, {255, 255, 255});
  image.drawText(kLeft, 16, chart.title, kInk, 2);
  const YAxis y{chart.y_min, chart.y_max, kTop, plot_h};
  drawYAxis(image, y, kLeft, plot_w, chart.y_label);

  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
  for (const auto& s : chart.series)
    for (const auto& p : s.points) x_min = std::min(x_min, p[0]), x_max = std::max(x_max, p[0]);
  for (const auto& [x, label] : chart.x_ticks)
    x_min = std::min(x_min, x), x_max = std::max(x_max, x);
  if (!std::isfinite(x_min)) x_min = 0, x_max = 1;
  if (x_max - x_min < 1e-12) x_min -= 0.5, x_max += 0.5;  // one x value: centred
  const double pad = 0.05 * (x_max - x_min);
  x_min -= pad, x_max += pad;
  auto px = [&](double x) { return kLeft + (x - x_min) / (x_max - x_min) * plot_w; };

  std::vector<std::pair<double, std::string>> ticks = chart.x_ticks;
  if (ticks.empty())
    for (int k = 0; k <= 4; ++k) {
      const double x = x_min + pad + (x_max - x_min - 2 * pad) * k / 4.0;
      ticks.emplace_back(x, fixed(x, 2));
    }
  for (const auto& [x, label] : ticks) {
    image.drawLine(px(x), kTop + plot_h, px(x), kTop + plot_h + 6, kInk);
    image.drawText(static_cast<int>(px(x)) - 4 * static_cast<int>(label.size()), kTop + plot_h + 12,
                   label, kInk, 2);
  }
  image.drawText(kLeft + plot_w / 2 - 4 * static_cast<int>(chart.x_label.size()), height - 34,
                 chart.x_label, kInk, 2);

  std::vector<std::string> names;
  std::vector<Rgb> colours;
  for (const auto& s : chart.series) {
    auto points = s.points;
    std::sort(points.begin(), points.end());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double x = px(points[i][0]), yy = y.at(points[i][1]);
      image.fillRect(static_cast<int>(x) - 3, static_cast<int>(yy) - 3, 7, 7, s.colour);
      if (i > 0) image.drawLine(px(points[i - 1][0]), y.at(points[i - 1][1]), x, yy, s.colour, 2);
    }
    names.push_back(s.name);
    colours.push_back(s.colour);
  }
  drawLegend(image, names, colours, width - kRight + 20, kTop + 10);
  return image;
}

Image renderBarChart(const BarChart& chart) {
  const int series = std::max<int>(1, static_cast<int>(chart.series.size()));
  const int bar = 26, group = series * bar + 40;
  const int plot_w = std::max(400, static_cast<int>(chart.groups.size()) * group);
  const int width = kLeft + plot_w + kRight, height = 560;
  const int plot_h = height - kTop - kBottom;
  Image image(width, height, {255, 255, 255});
  image.drawText(kLeft, 16, chart.title, kInk, 2);
  const YAxis y{0.0, chart.y_max, kTop, plot_h};
  drawYAxis(image, y, kLeft, plot_w, chart.y_label);
  const std::vector<Rgb> colours =
      chart.colours.empty() ? std::vector<Rgb>{{0, 114, 178}} : chart.colours;
  for (std::size_t g = 0; g < chart.groups.size() && g < chart.values.size(); ++g) {
    const int x0 = kLeft + 20 + static_cast<int>(g) * group;
    for (std::size_t s = 0; s < chart.values[g].size(); ++s) {
      const double v = chart.values[g][s];
      if (!std::isfinite(v)) continue;
      const int x = x0 + static_cast<int>(s) * bar;
      const int top = static_cast<int>(y.at(v));
      image.fillRect(x, top, bar - 4, kTop + plot_h - top, colours[s % colours.size()]);
      if (g < chart.whiskers.size() && s < chart.whiskers[g].size()) {
        const auto& [lo, hi] = chart.whiskers[g][s];
        if (std::isfinite(lo) && std::isfinite(hi)) {
          const double cx = x + (bar - 4) / 2.0;
          image.drawLine(cx, y.at(lo), cx, y.at(hi), kInk, 2);
          image.drawLine(cx - 5, y.at(lo), cx + 5, y.at(lo), kInk, 2);
          image.drawLine(cx - 5, y.at(hi), cx + 5, y.at(hi), kInk, 2);
        }
      }
    }
    image.drawText(x0, kTop + plot_h + 12, chart.groups[g], kInk, 2);
  }
  drawLegend(image, chart.series, colours, width - kRight + 20, kTop + 10);
  return image;
}

}  // namespace pipescan::core
