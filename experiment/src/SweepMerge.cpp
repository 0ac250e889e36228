#include "pipescan/experiment/SweepMerge.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/JsonFile.hpp"

namespace pipescan::experiment {

using namespace recognition;

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kMethods[] = {"descriptor", "bayesian", "semantic"};
constexpr const char* kDescriptors[] = {"cvfh", "ourcvfh"};

// "s2" before "s10": digit runs compare as numbers, the rest byte by byte.
bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t i1 = i, j1 = j;
      while (i1 < a.size() && a[i1] == '0') ++i1;
      while (j1 < b.size() && b[j1] == '0') ++j1;
      std::size_t i2 = i1, j2 = j1;
      while (i2 < a.size() && std::isdigit(static_cast<unsigned char>(a[i2]))) ++i2;
      while (j2 < b.size() && std::isdigit(static_cast<unsigned char>(b[j2]))) ++j2;
      if (i2 - i1 != j2 - j1) return i2 - i1 < j2 - j1;
      const int c = a.compare(i1, i2 - i1, b, j1, j2 - j1);
      if (c != 0) return c < 0;
      i = i2, j = j2;
      continue;
    }
    if (a[i] != b[j]) return a[i] < b[j];
    ++i, ++j;
  }
  return a.size() - i < b.size() - j;
}

SweepMethod readMethod(const json& m) {
  SweepMethod out;
  out.average_percent = m.at("average_recognition_percent").get<double>();
  out.mean_precision = m.at("mean_precision").get<double>();
  out.counts = m.at("counts").get<std::array<std::array<int, 6>, 6>>();
  out.unrecognised = m.at("unrecognised").get<std::array<int, 6>>();
  if (m.contains("by_range"))
    for (const json& b : m.at("by_range")) {
      RangeBin bin;
      bin.from_m = b.at("from_m").get<double>();
      bin.to_m = b.at("to_m").is_null() ? std::numeric_limits<double>::infinity()
                                        : b.at("to_m").get<double>();
      bin.observations = b.at("observations").get<int>();
      bin.correct = b.at("correct").get<int>();
      out.by_range.push_back(bin);
    }
  return out;
}

std::array<double, 3> trackingOf(const json& t) {
  return {t.at("pairing_precision").get<double>(), t.at("purity").get<double>(),
          t.at("fragmentation").get<double>()};
}

SweepCell readCell(const fs::path& dir) {
  const fs::path file = dir / "metrics.json";
  const json j = core::readJsonFile(file);
  SweepCell cell;
  cell.name = fs::absolute(dir).lexically_normal().filename().string();
  if (cell.name.empty()) cell.name = fs::absolute(dir).lexically_normal().parent_path().filename();
  try {
    if (!j.is_object() || !j.contains("setups") || !j.contains("headline_setup"))
      throw core::InputError("not a closed loop's metrics (no setups, no headline_setup)",
                             file.string());
    if (j.contains("settings"))
      for (const auto& [k, v] : j.at("settings").items()) cell.settings[k] = v.get<std::string>();
    cell.scans = j.at("scans").get<int>();
    cell.observations = j.at("observations").get<int>();
    cell.false_detections = j.at("false_detections").get<int>();
    cell.ijcbb = trackingOf(j.at("tracking").at("ijcbb"));
    cell.icnn = trackingOf(j.at("tracking").at("icnn"));
    cell.headline_setup = j.at("headline_setup").get<std::string>();
    const json* headline = nullptr;
    for (const json& s : j.at("setups"))
      if (s.at("name").get<std::string>() == cell.headline_setup) headline = &s;
    if (!headline)
      throw core::InputError("headline_setup '" + cell.headline_setup + "' is not in setups",
                             file.string());
    for (const char* d : kDescriptors) {
      const json& per = headline->at("descriptors");
      if (!per.contains(d)) continue;
      SweepDescriptor sd;
      sd.name = d;
      for (int k = 0; k < 3; ++k) sd.methods[k] = readMethod(per.at(d).at(kMethods[k]));
      cell.descriptors.push_back(sd);
    }
  } catch (const json::exception& e) {
    throw core::InputError(core::str("key missing or of the wrong type: ", e.what()),
                           file.string());
  }
  return cell;
}

std::string csvField(const std::string& v) {
  if (v.find_first_of(",\"\n") == std::string::npos) return v;
  std::string out = "\"";
  for (char c : v) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

const SweepDescriptor* findDescriptor(const SweepCell& c, const std::string& name) {
  for (const auto& d : c.descriptors)
    if (d.name == name) return &d;
  return nullptr;
}

}  // namespace

const std::vector<std::string>& sweepSettingColumns() {
  static const std::vector<std::string> columns = {
      "scene",          "objects",    "seed",        "noise_scale", "deskew",
      "database",       "descriptor", "association", "setup",       "profile",
      "reconstruction", "trajectory", "scans_limit"};
  return columns;
}

std::vector<SweepCell> readSweepCells(const std::vector<fs::path>& cell_dirs) {
  std::vector<SweepCell> cells;
  for (const fs::path& dir : cell_dirs) cells.push_back(readCell(dir));
  std::sort(cells.begin(), cells.end(),
            [](const SweepCell& a, const SweepCell& b) { return naturalLess(a.name, b.name); });
  for (std::size_t i = 1; i < cells.size(); ++i)
    if (cells[i].name == cells[i - 1].name)
      throw core::InputError(core::str("two cells are named '", cells[i].name,
                                       "' (each cell needs a folder name of its own)"));
  return cells;
}

std::string sweepTableCsv(const std::vector<SweepCell>& cells) {
  std::string csv = "cell";
  for (const auto& c : sweepSettingColumns()) csv += "," + c;
  csv +=
      ",scans,observations,false_detections,ijcbb_pairing_precision,ijcbb_purity,"
      "ijcbb_fragmentation,icnn_pairing_precision,icnn_purity,icnn_fragmentation,headline_setup";
  for (const char* d : kDescriptors)
    for (const char* m : kMethods) csv += core::str(",", d, "_", m, "_percent");
  csv += "\n";
  for (const SweepCell& c : cells) {
    csv += csvField(c.name);
    for (const auto& k : sweepSettingColumns()) {
      const auto it = c.settings.find(k);
      csv += "," + csvField(it == c.settings.end() ? "" : it->second);
    }
    csv += core::str(",", c.scans, ",", c.observations, ",", c.false_detections);
    for (const auto& t : {c.ijcbb, c.icnn})
      csv += core::str(",", core::fixed(t[0], 4), ",", core::fixed(t[1], 4), ",",
                       core::fixed(t[2], 3));
    csv += "," + csvField(c.headline_setup);
    for (const char* d : kDescriptors) {
      const SweepDescriptor* sd = findDescriptor(c, d);
      for (int k = 0; k < 3; ++k)
        csv += "," + (sd ? core::fixed(sd->methods[k].average_percent, 2) : std::string());
    }
    csv += "\n";
  }
  return csv;
}

std::string sweepRangeCsv(const std::vector<SweepCell>& cells) {
  std::string csv = "cell,descriptor,method,from_m,to_m,observations,correct\n";
  for (const SweepCell& c : cells)
    for (const SweepDescriptor& d : c.descriptors)
      for (int k = 0; k < 3; ++k)
        for (const RangeBin& b : d.methods[k].by_range)
          csv += core::str(csvField(c.name), ",", d.name, ",", kMethods[k], ",",
                           core::fixed(b.from_m, 2), ",",
                           std::isfinite(b.to_m) ? core::fixed(b.to_m, 2) : std::string("inf"), ",",
                           b.observations, ",", b.correct, "\n");
  return csv;
}

std::string sweepClassCsv(const std::vector<SweepCell>& cells) {
  std::string csv = "cell,descriptor,method,class_id,observations,correct\n";
  for (const SweepCell& c : cells)
    for (const SweepDescriptor& d : c.descriptors)
      for (int k = 0; k < 3; ++k)
        for (int i = 0; i < 6; ++i) {
          int row = d.methods[k].unrecognised[i];
          for (int j = 0; j < 6; ++j) row += d.methods[k].counts[i][j];
          if (row == 0) continue;
          csv += core::str(csvField(c.name), ",", d.name, ",", kMethods[k], ",", i + 1, ",", row,
                           ",", d.methods[k].counts[i][i], "\n");
        }
  return csv;
}

}  // namespace pipescan::experiment
