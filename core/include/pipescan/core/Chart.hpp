#pragma once

#include <array>
#include <string>
#include <vector>

#include "pipescan/core/Image.hpp"

namespace pipescan::core {

/// One line of a chart: points joined in x order, each drawn as a square marker.
struct ChartSeries {
  std::string name;                           ///< legend entry
  std::vector<std::array<double, 2>> points;  ///< (x, y) in the chart's units
  Rgb colour{0, 114, 178};
};

/// A line chart with a y range of its own (percentages by default).
struct LineChart {
  std::string title;
  std::string x_label, y_label;
  double y_min = 0, y_max = 100;  ///< y axis range, in the series' units
  /// x tick labels at given positions; empty: five evenly spaced numeric ticks.
  std::vector<std::pair<double, std::string>> x_ticks;
  std::vector<ChartSeries> series;
};

/// Bars in groups: `values[group][series]`, with optional whiskers (low, high) per bar.
struct BarChart {
  std::string title;
  std::string y_label;
  double y_max = 100;
  std::vector<std::string> groups;  ///< labels under each group
  std::vector<std::string> series;  ///< legend entries, one colour each
  std::vector<Rgb> colours;         ///< per series (cycled)
  std::vector<std::vector<double>> values;
  /// Empty, or per group and series the whisker's (low, high); NaN draws none.
  std::vector<std::vector<std::array<double, 2>>> whiskers;
};

/// Draws the chart on a white raster with axes, grid, labels and a legend.
Image renderLineChart(const LineChart& chart);
Image renderBarChart(const BarChart& chart);

}  // namespace pipescan::core
