// The benchmark's tables: one row a cell (results.csv), pooled figures per track with 95 %
// bootstrap intervals over structures (summary.csv), and report.md.
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/JsonFile.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/experiment/Benchmark.hpp"

namespace pipescan::experiment {

namespace fs = std::filesystem;
using core::fixed;
using nlohmann::json;

namespace {

constexpr const char* kDescriptors[] = {"cvfh", "ourcvfh"};  // first, in this order

// The headline's descriptors and classifiers: CVFH and OUR-CVFH first, then the others.
std::vector<std::string> slotsOf(const json& headline) {
  std::vector<std::string> out;
  for (const char* d : kDescriptors)
    if (headline.at("descriptors").contains(d)) out.push_back(d);
  for (const auto& [name, methods] : headline.at("descriptors").items())
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  return out;
}
constexpr const char* kMethods[] = {"descriptor", "bayesian", "semantic"};
constexpr int kResamples = 2000;  // bootstrap resamples: the 2.5 % tail holds 50 of them

double at(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

void readDescriptor(const json& m, const json& headline, const std::string& d, BenchmarkCell& c) {
  const json& methods = headline.at("descriptors").at(d);
  for (const char* k : kMethods) {
    const json& e = methods.at(k).at("end_to_end");
    const std::string key = core::str(d, "_", k);
    c.values.push_back({key + "_end_to_end", e.at("recognition").get<double>()});
    c.values.push_back(
        {key + "_end_to_end_mean_class", e.at("mean_class_recognition").get<double>()});
    c.values.push_back({key + "_average_recognition",
                        methods[k].at("average_recognition_percent").get<double>() / 100.0});
    c.counts.push_back(
        {key + "_end_to_end", {e.at("right").get<double>(), e.at("sightings").get<double>()}});
    for (int cls = 1; cls <= 6; ++cls) {
      const std::string id = std::to_string(cls);
      const json& pc = e.at("per_class");
      c.counts.push_back({core::str(key, "_class", cls),
                          pc.contains(id)
                              ? std::pair<double, double>{pc[id].at("right").get<double>(),
                                                          pc[id].at("in_view").get<double>()}
                              : std::pair<double, double>{0, 0}});
    }
  }
  const json& end = m.at("objects_at_end_right").at(d);
  c.values.push_back({core::str(d, "_objects_right"), end.at("share_right").get<double>()});
  c.counts.push_back({core::str(d, "_objects_right"),
                      {end.at("right").get<double>(), end.at("objects_in_view").get<double>()}});
  const json& twin = m.at("structure").at(d);
  const json score = twin.value("score", json::object());
  c.values.push_back({core::str(d, "_object_f1"), at(score, "object_f1")});
  c.values.push_back({core::str(d, "_connection_f1"), at(score, "connection_f1")});
  c.values.push_back({core::str(d, "_unaligned_position_error_m"),
                      at(score, "median_unaligned_position_error_m")});
  c.values.push_back({core::str(d, "_position_error_m"), at(score, "median_position_error_m")});
  c.values.push_back({core::str(d, "_angle_error_deg"), at(score, "median_angle_error_deg")});
}

// A mission without ground truth: what the closed loop estimated, nothing scored.
BenchmarkCell unscoredCell(const json& m, BenchmarkCell c) {
  c.scored = false;
  c.values = {
      {"scans", m.at("scans").get<double>()},
      {"detections", m.at("detections").get<double>()},
      {"slam_tracks", m.at("tracking").at("slam").at("tracks").get<double>()},
      {"slam_correction_rms_m", m.at("slam").at("correction_of_navigation_rms_m").get<double>()}};
  c.slots = slotsOf(m.at("setups").back());
  for (const std::string& d : c.slots) {
    double classified = 0;  // tracks seen twice or more given a class
    for (const json& o : m.at("objects"))
      classified += o.at("observations").get<int>() >= 2 && o.at("semantic").at(d).get<int>() > 0;
    c.values.push_back({d + "_tracks_classified", classified});
  }
  c.ok = true;
  return c;
}

}  // namespace

BenchmarkCell readBenchmarkCell(const fs::path& file, std::string track, std::string structure) {
  BenchmarkCell c;
  c.track = std::move(track);
  c.structure = std::move(structure);
  const json m = core::readJsonFile(file);
  try {
    if (!m.value("ground_truth", true)) return unscoredCell(m, std::move(c));
    const json& det = m.at("detection");
    const double scans = m.at("scans").get<double>();
    c.values = {{"scans", scans},
                {"sightings", det.at("sightings").get<double>()},
                {"detection_recall", det.at("recall").get<double>()},
                {"false_detections_per_scan", det.at("false_detections_per_scan").get<double>()}};
    c.counts = {
        {"detection_recall", {det.at("detected").get<double>(), det.at("sightings").get<double>()}},
        {"false_detections_per_scan", {det.at("false_detections").get<double>(), scans}}};
    const json& ij = m.at("tracking").at("ijcbb");
    const double made =
        ij.at("pairings").get<double>() + ij.at("pairings_with_false_detections").get<double>();
    c.values.push_back(
        {"ijcbb_pairings_correct_all", ij.at("pairing_precision_all").get<double>()});
    c.values.push_back({"ijcbb_pairings_correct", ij.at("pairing_precision").get<double>()});
    c.values.push_back({"ijcbb_purity", ij.at("purity").get<double>()});
    c.values.push_back({"ijcbb_fragmentation", ij.at("fragmentation").get<double>()});
    c.counts.push_back(
        {"ijcbb_pairings_correct_all", {ij.at("pairings_correct").get<double>(), made}});
    const json& slam = m.at("tracking").at("slam");
    c.counts.push_back({"slam_pairings_correct_all",
                        {slam.at("pairings_correct").get<double>(),
                         slam.at("pairings").get<double>() +
                             slam.at("pairings_with_false_detections").get<double>()}});
    for (const char* placement : {"dead_reckoning", "ijcbb", "slam"})
      c.values.push_back({core::str("ate_rmse_m_", placement),
                          m.at("trajectory").at(placement).at("ate_rmse_m").get<double>()});
    const json& headline = m.at("setups").back();
    c.slots = slotsOf(headline);
    for (const std::string& d : c.slots) readDescriptor(m, headline, d, c);
  } catch (const json::exception& e) {
    throw core::InputError(core::str("key missing or of the wrong type: ", e.what()),
                           file.string());
  }
  c.ok = true;
  return c;
}

namespace {

// A figure pooled over a set of cells (indices, repeats allowed): counts summed first.
using Statistic = std::function<double(const std::vector<const BenchmarkCell*>&)>;

std::pair<double, double> sumCounts(const std::vector<const BenchmarkCell*>& cells,
                                    const std::string& key) {
  double num = 0, den = 0;
  for (const BenchmarkCell* c : cells)
    for (const auto& [k, v] : c->counts)
      if (k == key) num += v.first, den += v.second;
  return {num, den};
}

Statistic pooledRatio(std::string key) {
  return [key](const std::vector<const BenchmarkCell*>& cells) {
    const auto [num, den] = sumCounts(cells, key);
    return den > 0 ? num / den : std::nan("");
  };
}

// The mean over the classes in view of each class's pooled share right.
Statistic meanOverClasses(std::string key) {
  return [key](const std::vector<const BenchmarkCell*>& cells) {
    double sum = 0;
    int classes = 0;
    for (int c = 1; c <= 6; ++c) {
      const auto [num, den] = sumCounts(cells, core::str(key, "_class", c));
      if (den > 0) sum += num / den, ++classes;
    }
    return classes > 0 ? sum / classes : std::nan("");
  };
}

Statistic meanValue(std::string key) {
  return [key](const std::vector<const BenchmarkCell*>& cells) {
    double sum = 0;
    int n = 0;
    for (const BenchmarkCell* c : cells)
      for (const auto& [k, v] : c->values)
        if (k == key && std::isfinite(v)) sum += v, ++n;
    return n > 0 ? sum / n : std::nan("");
  };
}

struct Figure {
  std::string name, meaning;
  Statistic statistic;
};

std::vector<Figure> figures(const std::vector<std::string>& slots) {
  std::vector<Figure> f = {
      {"detection_recall", "true objects in view (200 points or more) detected",
       pooledRatio("detection_recall")},
      {"false_detections_per_scan", "candidates matched to no true object, per scan",
       pooledRatio("false_detections_per_scan")},
      {"ijcbb_pairings_correct_all", "IJCBB pairings right, those with false detections counted",
       pooledRatio("ijcbb_pairings_correct_all")},
      {"slam_pairings_correct_all",
       "object SLAM pairings right, those with false detections counted",
       pooledRatio("slam_pairings_correct_all")},
  };
  for (const char* placement : {"dead_reckoning", "ijcbb", "slam"})
    f.push_back(
        {core::str("ate_rmse_m_", placement),
         core::str("scan positions placed by ", placement, ": ATE RMSE with no alignment, m, mean"),
         meanValue(core::str("ate_rmse_m_", placement))});
  for (const std::string& d : slots) {
    for (const char* m : kMethods) {
      const std::string k = core::str(d, "_", m);
      f.push_back({k + "_end_to_end_mean_class",
                   core::str(d, " ", m, ": end to end, mean over classes"), meanOverClasses(k)});
      f.push_back({k + "_end_to_end", core::str(d, " ", m, ": end to end, all sightings"),
                   pooledRatio(k + "_end_to_end")});
      f.push_back({k + "_average_recognition",
                   core::str(d, " ", m, ": the paper's average recognition (detected only), mean"),
                   meanValue(k + "_average_recognition")});
    }
    f.push_back({core::str(d, "_objects_right"),
                 core::str(d, ": true objects whose final class is right (missed: wrong)"),
                 pooledRatio(core::str(d, "_objects_right"))});
    for (const char* v : {"object_f1", "connection_f1", "unaligned_position_error_m",
                          "position_error_m", "angle_error_deg"})
      f.push_back({core::str(d, "_", v), core::str(d, ": rebuilt structure ", v, ", mean"),
                   meanValue(core::str(d, "_", v))});
  }
  return f;
}

struct Interval {
  double value = 0, low = 0, high = 0;
};

// The percentile interval of the statistic over structures resampled with replacement.
Interval bootstrap(const std::vector<const BenchmarkCell*>& cells, const Statistic& s,
                   std::uint64_t seed, std::uint64_t stream) {
  Interval out;
  out.value = s(cells);
  if (cells.empty()) return {std::nan(""), std::nan(""), std::nan("")};
  core::Rng rng(seed, stream);
  std::vector<double> draws;
  std::vector<const BenchmarkCell*> sample(cells.size());
  for (int b = 0; b < kResamples; ++b) {
    for (auto& c : sample) c = cells[rng.below(cells.size())];
    const double v = s(sample);
    if (std::isfinite(v)) draws.push_back(v);
  }
  if (draws.empty()) return {out.value, std::nan(""), std::nan("")};
  std::sort(draws.begin(), draws.end());
  out.low = draws[static_cast<std::size_t>(std::floor(0.025 * (draws.size() - 1)))];
  out.high = draws[static_cast<std::size_t>(std::ceil(0.975 * (draws.size() - 1)))];
  return out;
}

std::string number(double v, int digits = 4) {
  return std::isfinite(v) ? fixed(v, digits) : std::string();
}

std::string percent(const Interval& i) {
  if (!std::isfinite(i.value)) return "-";
  return core::str(fixed(100 * i.value, 1), " [", fixed(100 * i.low, 1), ", ",
                   fixed(100 * i.high, 1), "]");
}

std::string resultsCsv(const BenchmarkResult& r) {
  std::vector<std::string> columns;
  for (const auto& c : r.cells)
    for (const auto& [k, v] : c.values)
      if (std::find(columns.begin(), columns.end(), k) == columns.end()) columns.push_back(k);
  std::string csv = "track,structure,status";
  for (const auto& k : columns) csv += "," + k;
  csv += "\n";
  for (const auto& c : r.cells) {
    csv += core::str(c.track, ",", c.structure, ",",
                     !c.ok      ? "failed"
                     : c.scored ? "ok"
                                : "unscored");
    for (const auto& k : columns) {
      std::string cell;
      for (const auto& [key, v] : c.values)
        if (key == k) cell = number(v, 6);
      csv += "," + cell;
    }
    csv += "\n";
  }
  return csv;
}

// The cells of missions without ground truth: listed with what they estimated, in no figure.
std::string unscoredReport(const BenchmarkResult& r) {
  std::string md;
  for (const auto& c : r.cells) {
    if (!c.ok || c.scored) continue;
    if (md.empty())
      md = "\n## Missions without ground truth (not scored, in no figure above)\n\n| track | "
           "mission | scans | detections | SLAM tracks | SLAM's correction of navigation, RMS "
           "| tracks seen twice with a class, per descriptor |\n|---|---|---|---|---|---|---|\n";
    auto value = [&](const std::string& key) {
      for (const auto& [k, v] : c.values)
        if (k == key) return v;
      return std::nan("");
    };
    std::string classified;
    for (const auto& d : c.slots)
      classified += core::str(classified.empty() ? "" : ", ", d, " ",
                              number(value(d + "_tracks_classified"), 0));
    md += core::str("| ", c.track, " | ", c.structure, " | ", number(value("scans"), 0), " | ",
                    number(value("detections"), 0), " | ", number(value("slam_tracks"), 0), " | ",
                    number(value("slam_correction_rms_m"), 3), " m | ", classified, " |\n");
  }
  return md;
}

}  // namespace

void writeBenchmarkReport(const BenchmarkOptions& o, const BenchmarkSplit& split,
                          const std::vector<BenchmarkTrack>& tracks, const BenchmarkResult& r) {
  std::vector<std::string> slots;  // every cell's descriptors and classifiers, first seen first
  for (const auto& c : r.cells)
    for (const auto& d : c.slots)
      if (std::find(slots.begin(), slots.end(), d) == slots.end()) slots.push_back(d);
  const std::vector<Figure> all = figures(slots);
  std::map<std::string, std::map<std::string, Interval>> by_track;  // track -> figure
  std::string summary = "track,figure,structures,pooled,ci95_low,ci95_high,meaning\n";
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    std::vector<const BenchmarkCell*> cells;
    for (const auto& c : r.cells)
      if (c.ok && c.scored && c.track == tracks[t].name) cells.push_back(&c);
    for (std::size_t f = 0; f < all.size(); ++f) {
      const Interval i = bootstrap(cells, all[f].statistic, o.seed, 1000 * t + f);
      by_track[tracks[t].name][all[f].name] = i;
      summary +=
          core::str(tracks[t].name, ",", all[f].name, ",", cells.size(), ",", number(i.value), ",",
                    number(i.low), ",", number(i.high), ",\"", all[f].meaning, "\"\n");
    }
  }
  core::writeFileAtomic(o.out / "results.csv", resultsCsv(r));
  core::writeFileAtomic(o.out / "summary.csv", summary);

  std::string md = core::str(
      "# Benchmark, split '", split.name, "'\n\n", split.structures.size(), " structures x ",
      tracks.size(), " tracks = ", r.cells.size(), " cells, ", r.failed, " failed",
      o.scans > 0 ? core::str("; missions cut to their first ", o.scans, " scans") : "",
      ". The improved set-up, every structure scored in a closed loop of its own; the view "
      "database and the calibration shared per track. Percent, with the 95 % bootstrap "
      "interval over structures (",
      kResamples,
      " resamples). End to end: over every true "
      "object in a scan's view with 200 points or more, the share detected and given its true "
      "class at that scan (a missed object is wrong); the paper's average recognition counts "
      "detected objects only.\n\n| track | detected | false detections / scan | IJCBB pairings "
      "right | CVFH semantic, end to end (mean over classes) | CVFH semantic, all sightings | "
      "CVFH paper's average recognition | OUR-CVFH semantic, end to end (mean over classes) | "
      "objects right at the end (CVFH) |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& t : tracks) {
    auto& f = by_track[t.name];
    md += core::str("| ", t.name, " | ", percent(f["detection_recall"]), " | ",
                    number(f["false_detections_per_scan"].value, 2), " | ",
                    percent(f["ijcbb_pairings_correct_all"]), " | ",
                    percent(f["cvfh_semantic_end_to_end_mean_class"]), " | ",
                    percent(f["cvfh_semantic_end_to_end"]), " | ",
                    percent(f["cvfh_semantic_average_recognition"]), " | ",
                    percent(f["ourcvfh_semantic_end_to_end_mean_class"]), " | ",
                    percent(f["cvfh_objects_right"]), " |\n");
  }
  md +=
      "\nTracking and the scans' placement (§7): pairings right (those with false detections "
      "counted wrong) and the absolute trajectory error with no alignment (RMSE over a mission's "
      "scans, m, mean over structures):\n\n| track | IJCBB pairings right | SLAM pairings right | "
      "ATE dead reckoning | ATE IJCBB, chained | ATE SLAM |\n|---|---|---|---|---|---|\n";
  for (const auto& t : tracks) {
    auto& f = by_track[t.name];
    md += core::str("| ", t.name, " | ", percent(f["ijcbb_pairings_correct_all"]), " | ",
                    percent(f["slam_pairings_correct_all"]), " | ",
                    number(f["ate_rmse_m_dead_reckoning"].value, 3), " | ",
                    number(f["ate_rmse_m_ijcbb"].value, 3), " | ",
                    number(f["ate_rmse_m_slam"].value, 3), " |\n");
  }
  md +=
      "\nPer descriptor (and classifier, `--classifier-cmd`), the semantic estimate end to end "
      "(mean over classes) and the objects right at the end:\n\n| track |";
  for (const auto& d : slots) md += core::str(" ", d, " end to end | ", d, " objects right |");
  md += "\n|---|";
  for (std::size_t d = 0; d < slots.size(); ++d) md += "---|---|";
  md += "\n";
  for (const auto& t : tracks) {
    md += "| " + t.name + " |";
    for (const auto& d : slots)
      md += core::str(" ", percent(by_track[t.name][d + "_semantic_end_to_end_mean_class"]), " | ",
                      percent(by_track[t.name][d + "_objects_right"]), " |");
    md += "\n";
  }
  md +=
      "\nEvery figure per track, method and descriptor: summary.csv; per cell: results.csv; "
      "run times: times.csv (wall clock, the one file that differs between runs).\n";
  md += unscoredReport(r);
  if (r.failed > 0) {
    md += "\n## Failed cells\n\n";
    for (const auto& c : r.cells)
      if (!c.ok)
        md += core::str("- ", c.track, "/", c.structure, ", its log's last lines:\n\n```\n",
                        c.failure, "```\n");
  }
  core::writeFileAtomic(o.out / "report.md", md);
}

}  // namespace pipescan::experiment
