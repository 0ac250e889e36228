// The merged sweep's figures and report: every figure pools the cells (sums of counts, or
// means of per-cell rates), so a cell's weight never depends on the order it finished in.
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Chart.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/Median.hpp"
#include "pipescan/core/Version.hpp"
#include "pipescan/experiment/ClosedLoop.hpp"
#include "pipescan/experiment/SweepMerge.hpp"
#include "pipescan/recognition/database/Descriptors.hpp"

namespace pipescan::experiment {

using namespace recognition;

namespace fs = std::filesystem;

namespace {

using core::fixed;

constexpr const char* kMethodTitles[] = {"descriptor", "Bayesian", "semantic"};
constexpr const char* kMethodRows[] = {"DESC", "BAYS", "SEM"};
// Okabe-Ito: per descriptor a hue, lighter for the descriptor alone, darker for semantic.
constexpr core::Rgb kColours[2][3] = {{{170, 200, 230}, {86, 180, 233}, {0, 114, 178}},
                                      {{240, 200, 150}, {230, 159, 0}, {213, 94, 0}}};

std::string title(const std::string& d) {
  const auto t = parseDescriptor(d);
  return t ? descriptorTitle(*t) : d;
}

int descriptorIndex(const std::string& d) {
  return d == "cvfh" ? 0 : 1;
}

std::vector<std::string> descriptorsPresent(const std::vector<SweepCell>& cells) {
  std::vector<std::string> out;
  for (const char* d : {"cvfh", "ourcvfh"})
    for (const auto& c : cells)
      if (std::any_of(c.descriptors.begin(), c.descriptors.end(),
                      [&](const SweepDescriptor& x) { return x.name == d; })) {
        out.push_back(d);
        break;
      }
  return out;
}

// Per-cell average recognition of one descriptor and method (cells that ran it).
std::vector<double> rates(const std::vector<SweepCell>& cells, const std::string& d, int k) {
  std::vector<double> out;
  for (const auto& c : cells)
    for (const auto& x : c.descriptors)
      if (x.name == d) out.push_back(x.methods[k].average_percent);
  return out;
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

std::string settingOf(const SweepCell& c, const std::string& key) {
  const auto it = c.settings.find(key);
  return it == c.settings.end() ? std::string("-") : it->second;
}

// The settings that differ between cells (the grid's axes), besides the structure itself.
std::vector<std::string> varyingSettings(const std::vector<SweepCell>& cells) {
  std::vector<std::string> out;
  for (const auto& k : sweepSettingColumns()) {
    if (k == "scene" || k == "objects") continue;
    std::set<std::string> values;
    for (const auto& c : cells) values.insert(settingOf(c, k));
    if (values.size() > 1) out.push_back(k);
  }
  return out;
}

// Values in natural order for numbers ("0.5" before "2"), byte order otherwise.
std::vector<std::string> valuesOf(const std::vector<SweepCell>& cells, const std::string& key) {
  std::set<std::string> set;
  for (const auto& c : cells) set.insert(settingOf(c, key));
  std::vector<std::string> v(set.begin(), set.end());
  std::stable_sort(v.begin(), v.end(), [](const std::string& a, const std::string& b) {
    char* ea = nullptr;
    char* eb = nullptr;
    const double x = std::strtod(a.c_str(), &ea), y = std::strtod(b.c_str(), &eb);
    if (*ea == '\0' && *eb == '\0' && !a.empty() && !b.empty()) return x < y;
    return a < b;
  });
  return v;
}

// Pooled share correct of one descriptor and method per range bin: (from, to, obs, correct).
std::vector<RangeBin> pooledRange(const std::vector<SweepCell>& cells, const std::string& d,
                                  int k) {
  std::vector<RangeBin> out;
  for (const auto& c : cells)
    for (const auto& x : c.descriptors) {
      if (x.name != d) continue;
      for (const RangeBin& b : x.methods[k].by_range) {
        auto it = std::find_if(out.begin(), out.end(), [&](const RangeBin& o) {
          return o.from_m == b.from_m && o.to_m == b.to_m;
        });
        if (it == out.end()) {
          out.push_back({b.from_m, b.to_m, 0, 0});
          it = out.end() - 1;
        }
        it->observations += b.observations;
        it->correct += b.correct;
      }
    }
  std::sort(out.begin(), out.end(),
            [](const RangeBin& a, const RangeBin& b) { return a.from_m < b.from_m; });
  return out;
}

std::string binLabel(const RangeBin& b) {
  if (!std::isfinite(b.to_m)) return core::str(">", fixed(b.from_m, 1));
  if (b.from_m <= 0) return core::str("<", fixed(b.to_m, 1));
  return core::str(fixed(b.from_m, 1), "-", fixed(b.to_m, 1));
}

double binCentre(const RangeBin& b) {
  if (!std::isfinite(b.to_m)) return b.from_m + 0.25;
  if (b.from_m <= 0) return b.to_m - 0.25;
  return 0.5 * (b.from_m + b.to_m);
}

// Pooled recall per class: [class-1] = (observations, correct).
std::array<std::array<int, 2>, 6> pooledClasses(const std::vector<SweepCell>& cells,
                                                const std::string& d, int k) {
  std::array<std::array<int, 2>, 6> out{};
  for (const auto& c : cells)
    for (const auto& x : c.descriptors) {
      if (x.name != d) continue;
      for (int i = 0; i < 6; ++i) {
        int row = x.methods[k].unrecognised[i];
        for (int j = 0; j < 6; ++j) row += x.methods[k].counts[i][j];
        out[i][0] += row;
        out[i][1] += x.methods[k].counts[i][i];
      }
    }
  return out;
}

std::string percentOrDash(double v) {
  return std::isfinite(v) ? fixed(v, 1) : "-";
}

}  // namespace

core::Image renderSweepMethods(const std::vector<SweepCell>& cells) {
  core::BarChart chart;
  chart.title =
      core::str("Average recognition over ", cells.size(), " cells: mean, whiskers min to max");
  chart.y_label = "average recognition (%)";
  chart.series = {"descriptor", "Bayesian", "semantic"};
  chart.colours = {kColours[0][0], kColours[0][1], kColours[0][2]};
  for (const auto& d : descriptorsPresent(cells)) {
    chart.groups.push_back(title(d));
    chart.values.emplace_back();
    chart.whiskers.emplace_back();
    for (int k = 0; k < 3; ++k) {
      const auto v = rates(cells, d, k);
      chart.values.back().push_back(mean(v));
      chart.whiskers.back().push_back({v.empty() ? NAN : *std::min_element(v.begin(), v.end()),
                                       v.empty() ? NAN : *std::max_element(v.begin(), v.end())});
    }
  }
  return core::renderBarChart(chart);
}

core::Image renderSweepNoise(const std::vector<SweepCell>& cells) {
  core::LineChart chart;
  chart.title = "Average recognition against the scanner's noise scale (mean over cells)";
  chart.x_label = "noise scale (1 = the paper's device)";
  chart.y_label = "average recognition (%)";
  const auto noises = valuesOf(cells, "noise_scale");
  for (const auto& d : descriptorsPresent(cells))
    for (int k = 0; k < 3; ++k) {
      core::ChartSeries s{
          core::str(title(d), " ", kMethodTitles[k]), {}, kColours[descriptorIndex(d)][k]};
      for (const auto& n : noises) {
        std::vector<SweepCell> at;
        for (const auto& c : cells)
          if (settingOf(c, "noise_scale") == n) at.push_back(c);
        const double m = mean(rates(at, d, k));
        if (std::isfinite(m)) s.points.push_back({std::strtod(n.c_str(), nullptr), m});
      }
      chart.series.push_back(s);
    }
  for (const auto& n : noises) chart.x_ticks.emplace_back(std::strtod(n.c_str(), nullptr), n);
  return core::renderLineChart(chart);
}

core::Image renderSweepRange(const std::vector<SweepCell>& cells) {
  core::LineChart chart;
  chart.title = "Observations given their true class, by range (pooled over cells)";
  chart.x_label = "scanner to object, m";
  chart.y_label = "correct (%)";
  std::set<std::pair<double, std::string>> ticks;
  for (const auto& d : descriptorsPresent(cells))
    for (int k = 0; k < 3; ++k) {
      core::ChartSeries s{
          core::str(title(d), " ", kMethodTitles[k]), {}, kColours[descriptorIndex(d)][k]};
      for (const RangeBin& b : pooledRange(cells, d, k)) {
        if (b.observations == 0) continue;
        s.points.push_back({binCentre(b), 100.0 * b.correct / b.observations});
        ticks.insert({binCentre(b), binLabel(b)});
      }
      chart.series.push_back(s);
    }
  chart.x_ticks.assign(ticks.begin(), ticks.end());
  return core::renderLineChart(chart);
}

core::Image renderSweepClasses(const std::vector<SweepCell>& cells) {
  core::BarChart chart;
  chart.title = "Recall per class (pooled over cells)";
  chart.y_label = "recall (%)";
  const auto descriptors = descriptorsPresent(cells);
  for (const auto& d : descriptors)
    for (int k = 0; k < 3; ++k) {
      chart.series.push_back(core::str(title(d), " ", kMethodTitles[k]));
      chart.colours.push_back(kColours[descriptorIndex(d)][k]);
    }
  for (int c = 1; c <= 6; ++c) {
    std::vector<double> row;
    bool any = false;
    for (const auto& d : descriptors)
      for (int k = 0; k < 3; ++k) {
        const auto p = pooledClasses(cells, d, k)[c - 1];
        any = any || p[0] > 0;
        row.push_back(p[0] > 0 ? 100.0 * p[1] / p[0] : NAN);
      }
    if (!any) continue;
    chart.groups.push_back(core::labelName(static_cast<unsigned>(c)));
    chart.values.push_back(row);
  }
  return core::renderBarChart(chart);
}

namespace {

// A table's header cells for every descriptor and method, and the rule under them.
std::string methodColumns(const std::vector<std::string>& descriptors) {
  std::string out;
  for (const auto& d : descriptors)
    for (int k = 0; k < 3; ++k) out += core::str(" ", title(d), " ", kMethodRows[k], " |");
  return out;
}

std::string methodRule(const std::vector<std::string>& descriptors) {
  std::string out;
  for (std::size_t i = 0; i < 3 * descriptors.size(); ++i) out += "---|";
  return out;
}

// The report's title, what the cells hold and the grid's axes.
std::string reportHeader(const std::vector<SweepCell>& cells, const SweepMergeConfig& config) {
  std::string md;
  std::set<std::string> scenes;
  for (const auto& c : cells) scenes.insert(settingOf(c, "scene"));
  int observations = 0, false_detections = 0, scans = 0;
  for (const auto& c : cells)
    observations += c.observations, false_detections += c.false_detections, scans += c.scans;
  md = "# " + config.title + "\n\n";
  md += core::str(cells.size(), " closed-loop cells on ", scenes.size(), " structures: ", scans,
                  " scans, ", observations, " observations of true objects, ", false_detections,
                  " false detections. Merged by `pipescan merge` (", core::version(),
                  "); the table is `table.csv`, one row a cell.\n\n");
  const auto varying = varyingSettings(cells);
  if (!varying.empty()) {
    md += "The grid's axes:";
    for (const auto& k : varying) {
      md += core::str(" **", k, "** (");
      const auto v = valuesOf(cells, k);
      for (std::size_t i = 0; i < v.size(); ++i) md += (i ? ", " : "") + v[i];
      md += ")";
    }
    md += ".\n\n";
  }
  return md;
}

// Table 5 over the cells: each cell's average recognition, its spread, the paper's beside.
std::string reportAverages(const std::vector<SweepCell>& cells,
                           const std::vector<std::string>& descriptors) {
  std::string md;
  md += "## Average recognition (Table 5) over the cells\n\n";
  md +=
      "Per cell the mean recall over the classes present, then its spread over the cells; "
      "the paper's one run on its real data beside.\n\n";
  md +=
      "| descriptor | method | cells | mean | median | min | max | paper |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const auto& d : descriptors)
    for (int k = 0; k < 3; ++k) {
      const auto v = rates(cells, d, k);
      if (v.empty()) continue;
      const auto t = parseDescriptor(d);
      md += core::str("| ", title(d), " | ", kMethodRows[k], " | ", v.size(), " | ",
                      percentOrDash(mean(v)), " | ", fixed(core::median(v), 1), " | ",
                      fixed(*std::min_element(v.begin(), v.end()), 1), " | ",
                      fixed(*std::max_element(v.begin(), v.end()), 1), " | ",
                      t ? fixed(paperRow(*t, k).average_percent, 1) : "-", " |\n");
    }
  md += "\n![methods](methods.png)\n\n";
  return md;
}

// One table per setting the grid varies: the cells' mean with each value.
std::string reportBySetting(const std::vector<SweepCell>& cells,
                            const std::vector<std::string>& descriptors) {
  std::string md;
  const auto varying = varyingSettings(cells);
  for (const auto& key : varying) {
    md += core::str("## By ", key,
                    "\n\nMean average recognition (%) of the cells with each value.\n\n| ", key,
                    " | cells |");
    md += methodColumns(descriptors);
    md += "\n|---|---|";
    md += methodRule(descriptors);
    md += "\n";
    for (const auto& value : valuesOf(cells, key)) {
      std::vector<SweepCell> at;
      for (const auto& c : cells)
        if (settingOf(c, key) == value) at.push_back(c);
      md += core::str("| ", value, " | ", at.size(), " |");
      for (const auto& d : descriptors)
        for (int k = 0; k < 3; ++k)
          md += core::str(" ", percentOrDash(mean(rates(at, d, k))), " |");
      md += "\n";
    }
    md += "\n";
    if (key == "noise_scale") md += "![noise](noise.png)\n\n";
  }
  return md;
}

// Observations given their true class by range, pooled over the cells.
std::string reportByRange(const std::vector<SweepCell>& cells,
                          const std::vector<std::string>& descriptors) {
  std::string md;
  md +=
      "## By range\n\nObservations given their true class, pooled over the cells (the "
      "database's views were taken from 2.75 m).\n\n| range (m) |";
  md += methodColumns(descriptors);
  md += " observations |\n|---|";
  md += methodRule(descriptors);
  md += "---|\n";
  if (!descriptors.empty()) {
    const auto bins = pooledRange(cells, descriptors[0], 0);
    for (std::size_t b = 0; b < bins.size(); ++b) {
      if (bins[b].observations == 0) continue;
      md += "| " + binLabel(bins[b]) + " |";
      for (const auto& d : descriptors)
        for (int k = 0; k < 3; ++k) {
          const auto here = pooledRange(cells, d, k);
          md += " " +
                (b < here.size() && here[b].observations > 0
                     ? fixed(100.0 * here[b].correct / here[b].observations, 1)
                     : std::string("-")) +
                " |";
        }
      md += core::str(" ", bins[b].observations, " |\n");
    }
  }
  return md;
}

// Recall per class, pooled over the cells.
std::string reportByClass(const std::vector<SweepCell>& cells,
                          const std::vector<std::string>& descriptors) {
  std::string md;
  md +=
      "\n![range](range.png)\n\n## By class\n\nRecall per class, pooled over the cells.\n\n| "
      "class |";
  md += methodColumns(descriptors);
  md += " observations |\n|---|";
  md += methodRule(descriptors);
  md += "---|\n";
  for (int c = 1; c <= 6; ++c) {
    if (descriptors.empty()) break;
    const int n = pooledClasses(cells, descriptors[0], 0)[c - 1][0];
    if (n == 0) continue;
    md += "| " + core::labelName(static_cast<unsigned>(c)) + " |";
    for (const auto& d : descriptors)
      for (int k = 0; k < 3; ++k) {
        const auto p = pooledClasses(cells, d, k)[c - 1];
        md += " " + (p[0] > 0 ? fixed(100.0 * p[1] / p[0], 1) : std::string("-")) + " |";
      }
    md += core::str(" ", n, " |\n");
  }
  return md;
}

// One row a cell.
std::string reportCells(const std::vector<SweepCell>& cells,
                        const std::vector<std::string>& descriptors) {
  std::string md;
  md +=
      "\n![classes](classes.png)\n\n## Cells\n\n| cell | scene | objects | scans | "
      "observations | IJCBB pairings correct (%) |";
  md += methodColumns(descriptors);
  md += "\n|---|---|---|---|---|---|";
  md += methodRule(descriptors);
  md += "\n";
  for (const auto& c : cells) {
    md += core::str("| ", c.name, " | ", settingOf(c, "scene"), " | ", settingOf(c, "objects"),
                    " | ", c.scans, " | ", c.observations, " | ", fixed(100 * c.ijcbb[0], 1), " |");
    for (const auto& d : descriptors)
      for (int k = 0; k < 3; ++k) {
        double v = NAN;
        for (const auto& x : c.descriptors)
          if (x.name == d) v = x.methods[k].average_percent;
        md += " " + percentOrDash(v) + " |";
      }
    md += "\n";
  }
  return md;
}

}  // namespace

void writeSweepMerge(const std::vector<SweepCell>& cells, const fs::path& out,
                     const SweepMergeConfig& config) {
  fs::create_directories(out);
  core::writeFileAtomic(out / "table.csv", sweepTableCsv(cells));
  core::writeFileAtomic(out / "by-range.csv", sweepRangeCsv(cells));
  core::writeFileAtomic(out / "by-class.csv", sweepClassCsv(cells));
  core::writePng(renderSweepMethods(cells), out / "methods.png");
  core::writePng(renderSweepNoise(cells), out / "noise.png");
  core::writePng(renderSweepRange(cells), out / "range.png");
  core::writePng(renderSweepClasses(cells), out / "classes.png");
  const auto descriptors = descriptorsPresent(cells);
  core::writeFileAtomic(out / "report.md",
                        reportHeader(cells, config) + reportAverages(cells, descriptors) +
                            reportBySetting(cells, descriptors) +
                            reportByRange(cells, descriptors) + reportByClass(cells, descriptors) +
                            reportCells(cells, descriptors));
}

}  // namespace pipescan::experiment
