#pragma once

#include <array>
#include <filesystem>
#include <string>

namespace pipescan::recognition {

/// P(Z|X) of §3.2 for the six classes of Table 1 (ids 1..6): P[i][j] = P(Z = class j+1
/// recognised | X = class i+1 true). Every row sums to 1 and no cell is 0, so no observation
/// can make a class impossible.
struct ObservationModel {
  std::array<std::array<double, 6>, 6> P{};
  std::string source;  ///< where it came from, for the report
};

/// Row-normalised counts with one added to every cell (Laplace's rule, as
/// ConfusionMatrix::observationModel does): counts[i][j] = observations of true class i+1
/// recognised as j+1.
ObservationModel observationModelFromCounts(const std::array<std::array<int, 6>, 6>& counts,
                                            const std::string& source);

/// Reads `pipescan confusion`'s observation-<d>.json (keys class_ids and P) or a closed loop's
/// crop-measured model (the same keys). Throws core::InputError naming the file and the key.
ObservationModel loadObservationModel(const std::filesystem::path& file);

/// Writes the model in the format loadObservationModel reads, atomically.
void writeObservationModel(const ObservationModel& model, const std::string& descriptor,
                           const std::filesystem::path& file);

}  // namespace pipescan::recognition
