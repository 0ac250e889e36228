#include "pipescan/recognition/estimation/ObservationModel.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/JsonFile.hpp"

namespace pipescan::recognition {

using nlohmann::json;

ObservationModel observationModelFromCounts(const std::array<std::array<int, 6>, 6>& counts,
                                            const std::string& source) {
  ObservationModel m;
  m.source = source;
  for (int i = 0; i < 6; ++i) {
    double total = 6.0;
    for (int j = 0; j < 6; ++j) total += counts[i][j];
    for (int j = 0; j < 6; ++j) m.P[i][j] = (counts[i][j] + 1.0) / total;
  }
  return m;
}

ObservationModel loadObservationModel(const std::filesystem::path& file) {
  const std::string name = file.string();
  const json j = core::readJsonFile(file);
  ObservationModel m;
  m.source = name;
  try {
    const auto ids = j.at("class_ids").get<std::vector<int>>();
    const auto P = j.at("P").get<std::vector<std::vector<double>>>();
    if (ids.size() != 6 || P.size() != 6)
      throw core::InputError("class_ids and P must cover the six classes 1..6", name);
    std::vector<int> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    if (sorted != std::vector<int>{1, 2, 3, 4, 5, 6})
      throw core::InputError("class_ids must hold each of the classes 1..6 once", name);
    for (std::size_t r = 0; r < 6; ++r) {
      const int i = ids[r] - 1;
      if (i < 0 || i > 5) throw core::InputError(core::str("class_ids: no class ", ids[r]), name);
      if (P[r].size() != 6) throw core::InputError(core::str("P row ", r, ": not 6 values"), name);
      double sum = 0;
      for (std::size_t c = 0; c < 6; ++c) {
        const int jc = ids[c] - 1;
        const double v = P[r][c];
        if (!std::isfinite(v) || v <= 0 || v > 1)
          throw core::InputError(core::str("P[", r, "][", c, "] = ", v, " is not in (0, 1]"), name);
        m.P[i][jc] = v;
        sum += v;
      }
      if (std::abs(sum - 1.0) > 1e-6)
        throw core::InputError(core::str("P row ", r, " sums to ", sum, ", not 1"), name);
    }
  } catch (const json::exception& e) {
    throw core::InputError(core::str("key missing or of the wrong type: ", e.what()), name);
  }
  return m;
}

void writeObservationModel(const ObservationModel& model, const std::string& descriptor,
                           const std::filesystem::path& file) {
  json P = json::array();
  for (const auto& row : model.P) P.push_back(row);
  const json j = {{"descriptor", descriptor},
                  {"class_ids", {1, 2, 3, 4, 5, 6}},
                  {"meaning", "P[i][j] = P(Z = class j recognised | X = class i true)"},
                  {"P", P},
                  {"source", model.source}};
  core::writeFileAtomic(file, j.dump(2) + "\n");
}

}  // namespace pipescan::recognition
