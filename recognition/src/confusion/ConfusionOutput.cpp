#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/recognition/PaperTables.hpp"
#include "pipescan/recognition/confusion/Confusion.hpp"

namespace pipescan::recognition {
namespace {

using nlohmann::json;

constexpr core::Rgb kInk{40, 40, 40};
constexpr core::Rgb kGrid{220, 224, 230};

// White to the paper's blue, by percent.
core::Rgb heat(double percent) {
  const double f = std::clamp(percent / 100.0, 0.0, 1.0);
  auto mix = [f](double a, double b) { return static_cast<std::uint8_t>(a + f * (b - a)); };
  return {mix(255, 20), mix(255, 70), mix(255, 160)};
}

std::string number(double v, int decimals) {
  return core::fixed(v, decimals);
}

std::string stem(const ConfusionMatrix& m) {
  return std::string("-") + descriptorName(m.descriptor);
}

}  // namespace

std::vector<std::pair<int, std::vector<double>>> paperSyntheticRows(DescriptorType type) {
  std::vector<std::pair<int, std::vector<double>>> out;
  for (const paper::SynRow& row : paper::kTable3Syn)
    if (row.descriptor == type)
      out.push_back({row.true_class, {row.percent.begin(), row.percent.end()}});
  return out;
}

void writeConfusion(const ConfusionMatrix& m, const std::filesystem::path& dir) {
  json names = json::array();
  for (const auto& k : m.classes) names.push_back(k.name);
  json ids = json::array();
  for (const auto& k : m.classes) ids.push_back(k.id);
  const auto percent = m.percent();
  const json j = {{"descriptor", descriptorName(m.descriptor)},
                  {"classes", names},
                  {"class_ids", ids},
                  {"counts", m.counts},
                  {"percent", percent},
                  {"mean_recall_percent", m.meanDiagonal()},
                  {"noise", m.noise_m},
                  {"resolution", m.resolution_m},
                  {"views_per_class", m.views_per_class},
                  {"redrawn_views", m.redrawn}};
  core::writeFileAtomic(dir / ("confusion" + stem(m) + ".json"), j.dump(2) + "\n");

  std::string csv = "true\\recognised";
  for (const auto& k : m.classes) csv += "," + k.name;
  csv += "\n";
  for (std::size_t r = 0; r < m.counts.size(); ++r) {
    csv += m.classes[r].name;
    for (int c : m.counts[r]) csv += "," + std::to_string(c);
    csv += "\n";
  }
  core::writeFileAtomic(dir / ("confusion" + stem(m) + ".csv"), csv);

  const json model = {{"descriptor", descriptorName(m.descriptor)},
                      {"classes", names},
                      {"class_ids", ids},
                      {"meaning",
                       "P[i][j] = P(Z = class j recognised | X = class i true), "
                       "(counts + 1) / (row total + classes)"},
                      {"P", m.observationModel()},
                      {"noise", m.noise_m},
                      {"resolution", m.resolution_m}};
  core::writeFileAtomic(dir / ("observation" + stem(m) + ".json"), model.dump(2) + "\n");
  core::writePng(renderConfusion(m), dir / ("confusion" + stem(m) + ".png"));
}

std::string confusionTable(const ConfusionMatrix& m) {
  const auto p = m.percent();
  const auto paper = paperSyntheticRows(m.descriptor);
  std::string out =
      core::str(descriptorTitle(m.descriptor), ": ", m.views_per_class,
                " test views per class, noise ", m.noise_m * 1e3, " mm, resolution ",
                m.resolution_m * 1e3, " mm (percent; rows true, columns recognised)\n");
  char line[256];
  std::snprintf(line, sizeof line, "  %-18s", "");
  out += line;
  for (std::size_t c = 0; c < m.classes.size(); ++c) {
    std::snprintf(line, sizeof line, "%6d", m.classes[c].id);
    out += line;
  }
  out += paper.empty() ? "\n" : "     paper SYN\n";
  for (std::size_t r = 0; r < p.size(); ++r) {
    std::snprintf(line, sizeof line, "  %d %-16s", m.classes[r].id, m.classes[r].name.c_str());
    out += line;
    for (double v : p[r]) {
      std::snprintf(line, sizeof line, "%6.0f", v);
      out += line;
    }
    for (const auto& [id, row] : paper)
      if (id == m.classes[r].id) {
        out += "    ";
        for (double v : row) {
          std::snprintf(line, sizeof line, "%4.0f", v);
          out += line;
        }
      }
    out += "\n";
  }
  out += core::str("  mean recall ", number(m.meanDiagonal(), 1), " %");
  if (!paper.empty()) {
    double ours = 0, theirs = 0;
    for (const auto& [id, row] : paper)
      for (std::size_t r = 0; r < m.classes.size(); ++r)
        if (m.classes[r].id == id) {
          ours += p[r][r];
          theirs += row[static_cast<std::size_t>(id - 1)];
        }
    out += core::str("; over the paper's five classes ", number(ours / paper.size(), 1),
                     " % (paper SYN ", number(theirs / paper.size(), 1), " %)");
  }
  return out + "\n";
}

core::Image renderHeatmap(const std::string& title, const std::vector<std::string>& notes,
                          const std::vector<ObjectClass>& classes,
                          const std::vector<std::vector<double>>& percent) {
  const int n = static_cast<int>(classes.size());
  const int cell = 72, left = 250, top = 90;
  const int footer = 44 + 28 * static_cast<int>(notes.size() > 1 ? notes.size() - 1 : 0);
  core::Image image(std::max(left + n * cell + 30, 680), top + n * cell + footer + 38,
                    {255, 255, 255});
  image.drawText(20, 16, title, kInk, 3);
  if (!notes.empty()) image.drawText(20, 54, notes[0], kInk, 2);
  for (int r = 0; r < n; ++r) {
    image.drawText(20, top + r * cell + cell / 2 - 6,
                   core::str(classes[r].id, " ", classes[r].name), kInk, 2);
    for (int c = 0; c < n; ++c) {
      const double v = percent[r][c];
      if (!std::isfinite(v)) {  // a class never observed: no row to show
        image.fillRect(left + c * cell, top + r * cell, cell - 2, cell - 2, kGrid);
        image.drawText(left + c * cell + 30, top + r * cell + cell / 2 - 8, "-", kInk, 2);
        continue;
      }
      image.fillRect(left + c * cell, top + r * cell, cell - 2, cell - 2, heat(v));
      const core::Rgb text = v > 55 ? core::Rgb{255, 255, 255} : kInk;
      image.drawText(left + c * cell + 18, top + r * cell + cell / 2 - 8, number(v, 0), text, 2);
    }
  }
  for (int c = 0; c < n; ++c)
    image.drawText(left + c * cell + cell / 2 - 6, top + n * cell + 10,
                   std::to_string(classes[c].id), kInk, 2);
  image.drawText(20, top + n * cell + 44, "rows: true class, columns: recognised class", kInk, 2);
  for (std::size_t k = 1; k < notes.size(); ++k)
    image.drawText(20, top + n * cell + 44 + 28 * static_cast<int>(k), notes[k], kInk, 2);
  return image;
}

core::Image renderConfusion(const ConfusionMatrix& m) {
  return renderHeatmap(core::str(descriptorTitle(m.descriptor), " confusion matrix (%)"),
                       {core::str("noise ", number(m.noise_m * 1e3, 2), " mm, resolution ",
                                  number(m.resolution_m * 1e3, 1), " mm, mean recall ",
                                  number(m.meanDiagonal(), 1), " %"),
                        core::str(m.views_per_class, " test views per class")},
                       m.classes, m.percent());
}

core::Image renderRecallPlot(const std::vector<SweepResult>& sweep) {
  const int width = 900, height = 560, left = 80, right = 260, top = 50, bottom = 70;
  core::Image image(width, height, {255, 255, 255});
  if (sweep.empty()) return image;
  double max_noise = 0;
  for (const auto& s : sweep) max_noise = std::max(max_noise, s.noise_m);
  if (max_noise <= 0) max_noise = 1e-3;
  const int plot_w = width - left - right, plot_h = height - top - bottom;
  auto px = [&](double noise, double recall) {
    return Eigen::Vector2d(left + noise / max_noise * plot_w,
                           top + (1.0 - recall / 100.0) * plot_h);
  };
  for (int k = 0; k <= 10; ++k) {
    const double y = top + k * plot_h / 10.0;
    image.drawLine(left, y, left + plot_w, y, kGrid);
    image.drawText(left - 46, static_cast<int>(y) - 7, std::to_string(100 - 10 * k), kInk, 2);
  }
  image.drawLine(left, top, left, top + plot_h, kInk);
  image.drawLine(left, top + plot_h, left + plot_w, top + plot_h, kInk);
  for (int k = 0; k <= 4; ++k) {
    const double noise = max_noise * k / 4;
    image.drawText(static_cast<int>(px(noise, 0).x()) - 18, top + plot_h + 10,
                   number(noise * 1e3, 2), kInk, 2);
  }
  image.drawText(left + plot_w / 2 - 60, height - 30, "noise sigma (mm)", kInk, 2);
  image.drawText(left, 16, "mean recall (%) against noise, per descriptor and resolution", kInk, 2);

  // One series per (descriptor, resolution), points in noise order.
  std::vector<std::pair<std::string, std::vector<Eigen::Vector2d>>> series;
  for (const auto& s : sweep)
    for (const auto& m : s.matrices) {
      const std::string name =
          core::str(descriptorTitle(m.descriptor), " @ ", number(m.resolution_m * 1e3, 1), " mm");
      auto it = std::find_if(series.begin(), series.end(),
                             [&](const auto& e) { return e.first == name; });
      if (it == series.end()) {
        series.push_back({name, {}});
        it = series.end() - 1;
      }
      it->second.push_back(px(m.noise_m, m.meanDiagonal()));
    }
  const core::Rgb palette[] = {{0, 114, 178}, {213, 94, 0},   {0, 158, 115},   {204, 121, 167},
                               {230, 159, 0}, {86, 180, 233}, {120, 120, 120}, {0, 0, 0}};
  for (std::size_t k = 0; k < series.size(); ++k) {
    auto& points = series[k].second;
    std::sort(points.begin(), points.end(),
              [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() < b.x(); });
    const core::Rgb c = palette[k % 8];
    for (std::size_t i = 0; i < points.size(); ++i) {
      image.fillRect(static_cast<int>(points[i].x()) - 3, static_cast<int>(points[i].y()) - 3, 7, 7,
                     c);
      if (i > 0)
        image.drawLine(points[i - 1].x(), points[i - 1].y(), points[i].x(), points[i].y(), c, 2);
    }
    const int y = top + 10 + static_cast<int>(k) * 24;
    image.fillRect(width - right + 20, y, 14, 14, c);
    image.drawText(width - right + 42, y, series[k].first, kInk, 2);
  }
  return image;
}

}  // namespace pipescan::recognition
