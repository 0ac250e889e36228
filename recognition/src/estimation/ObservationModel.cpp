#include "pipescan/recognition/estimation/ObservationModel.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/JsonFile.hpp"

namespace pipescan::recognition {
namespace {

using nlohmann::json;
using Matrix = ObservationModel::Matrix;

// One P(Z|X) as written: rows and columns in the order of `ids`, each row a distribution
// with no cell 0. `key` names it in errors ("P", "bands[1].P").
Matrix readMatrix(const json& P, const std::vector<int>& ids, const std::string& key,
                  const std::string& name, bool rows_sum_to_one = true) {
  const auto rows = P.get<std::vector<std::vector<double>>>();
  if (rows.size() != 6) throw core::InputError(key + " must cover the six classes 1..6", name);
  Matrix m{};
  for (std::size_t r = 0; r < 6; ++r) {
    if (rows[r].size() != 6)
      throw core::InputError(core::str(key, " row ", r, ": not 6 values"), name);
    double sum = 0;
    for (std::size_t c = 0; c < 6; ++c) {
      const double v = rows[r][c];
      if (!std::isfinite(v) || v <= 0 || v > 1)
        throw core::InputError(core::str(key, "[", r, "][", c, "] = ", v, " is not in (0, 1]"),
                               name);
      m[ids[r] - 1][ids[c] - 1] = v;
      sum += v;
    }
    if (rows_sum_to_one && std::abs(sum - 1.0) > 1e-6)
      throw core::InputError(core::str(key, " row ", r, " sums to ", sum, ", not 1"), name);
  }
  return m;
}

json matrixJson(const Matrix& m) {
  json P = json::array();
  for (const auto& row : m) P.push_back(row);
  return P;
}

}  // namespace

const Matrix& ObservationModel::forMargin(double margin) const {
  if (bands.empty()) return P;
  std::size_t b = 0;
  while (b + 1 < bands.size() && margin >= bands[b + 1].min_margin) ++b;
  return bands[b].P;
}

Matrix probabilitiesFromCounts(const ClassCounts& counts) {
  Matrix P{};
  for (int i = 0; i < 6; ++i) {
    double total = 6.0;
    for (int j = 0; j < 6; ++j) total += counts[i][j];
    for (int j = 0; j < 6; ++j) P[i][j] = (counts[i][j] + 1.0) / total;
  }
  return P;
}

std::vector<Matrix> jointProbabilitiesFromCounts(const std::vector<ClassCounts>& per_band) {
  std::vector<Matrix> P(per_band.size(), Matrix{});
  for (int i = 0; i < 6; ++i) {
    double total = 0;
    for (const ClassCounts& counts : per_band)
      for (int j = 0; j < 6; ++j) total += counts[i][j] + 1.0;
    for (std::size_t b = 0; b < per_band.size(); ++b)
      for (int j = 0; j < 6; ++j) P[b][i][j] = (per_band[b][i][j] + 1.0) / total;
  }
  return P;
}

ObservationModel observationModelFromCounts(const ClassCounts& counts, const std::string& source) {
  ObservationModel m;
  m.source = source;
  m.P = probabilitiesFromCounts(counts);
  return m;
}

ObservationModel loadObservationModel(const std::filesystem::path& file) {
  const std::string name = file.string();
  const json j = core::readJsonFile(file);
  ObservationModel m;
  // What the matrix was measured on when the file says, else the file's name: never the folder
  // it was read from, which would put the reader's paths into the results.
  m.source = j.is_object() && j.contains("source") && j["source"].is_string()
                 ? j["source"].get<std::string>()
                 : file.filename().string();
  try {
    const auto ids = j.at("class_ids").get<std::vector<int>>();
    std::vector<int> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    if (sorted != std::vector<int>{1, 2, 3, 4, 5, 6})
      throw core::InputError("class_ids must hold each of the classes 1..6 once", name);
    m.P = readMatrix(j.at("P"), ids, "P", name);
    if (j.contains("bands")) {
      if (!j["bands"].is_array())
        throw core::InputError("bands is not a list of {min_margin, views, P}", name);
      double last = 0;
      for (std::size_t b = 0; b < j.at("bands").size(); ++b) {
        const json& band = j["bands"][b];
        const std::string key = core::str("bands[", b, "]");
        ObservationModel::Band out;
        out.min_margin = band.at("min_margin").get<double>();
        if (!std::isfinite(out.min_margin) || out.min_margin < 1 || out.min_margin <= last)
          throw core::InputError(core::str(key, ".min_margin = ", out.min_margin,
                                           ": margins are 1 or more, in ascending order"),
                                 name);
        last = out.min_margin;
        if (band.contains("views")) {
          if (!band["views"].is_number_unsigned())
            throw core::InputError(key + ".views is not a count of views", name);
          out.views = band["views"].get<std::size_t>();
        }
        out.P = readMatrix(band.at("P"), ids, key + ".P", name, false);
        m.bands.push_back(out);
      }
      // P(Z, B | X): for each true class the cells of every band together sum to 1.
      for (int i = 0; i < 6; ++i) {
        double sum = 0;
        for (const auto& band : m.bands)
          for (double v : band.P[i]) sum += v;
        if (!m.bands.empty() && std::abs(sum - 1.0) > 1e-6)
          throw core::InputError(core::str("bands: class ", i + 1, "'s cells sum to ", sum,
                                           " over the bands, not 1 (they hold P(Z, B | X))"),
                                 name);
      }
    }
  } catch (const json::exception& e) {
    throw core::InputError(core::str("key missing or of the wrong type: ", e.what()), name);
  }
  return m;
}

json observationModelJson(const ObservationModel& model) {
  json j = {{"P", matrixJson(model.P)}};
  if (model.bands.empty()) return j;
  json bands = json::array();
  for (const auto& b : model.bands)
    bands.push_back({{"min_margin", b.min_margin}, {"views", b.views}, {"P", matrixJson(b.P)}});
  j["bands"] = bands;
  j["bands_meaning"] =
      "P(Z, B | X): the probability that a view of class X is recognised as Z with a margin "
      "(second-best class distance over the best's) in band B, min_margin or more up to the "
      "next band's; a class's cells over every band sum to 1";
  return j;
}

void writeObservationModel(const ObservationModel& model, const std::string& descriptor,
                           const std::filesystem::path& file) {
  json j = observationModelJson(model);
  j["descriptor"] = descriptor;
  j["class_ids"] = {1, 2, 3, 4, 5, 6};
  j["meaning"] = "P[i][j] = P(Z = class j recognised | X = class i true)";
  j["source"] = model.source;
  core::writeFileAtomic(file, j.dump(2) + "\n");
}

}  // namespace pipescan::recognition
