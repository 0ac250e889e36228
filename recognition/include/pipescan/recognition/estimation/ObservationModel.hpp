#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace pipescan::recognition {

/// P(Z|X) of §3.2 for the six classes of Table 1 (ids 1..6): P[i][j] = P(Z = class j+1
/// recognised | X = class i+1 true). Every row sums to 1 and no cell is 0, so no observation
/// can make a class impossible.
struct ObservationModel {
  using Matrix = std::array<std::array<double, 6>, 6>;
  /// The views whose margin (second-best class distance over the best's) is `min_margin` or
  /// more, up to the next band's: P holds P(Z = z, B = this band | X), so that a view brings
  /// both what it was recognised as and how sure the recognition was (a class whose views are
  /// rarely sure gains from a sure one less than P(Z | X, B) would say). Over every band, a
  /// row's cells sum to 1.
  struct Band {
    double min_margin = 1.0;
    std::size_t views = 0;  ///< the views it was counted on (0: not counted, given)
    Matrix P{};
  };
  Matrix P{};  ///< every view
  /// P(Z, B | X) per band of the margin, ascending; empty: P for every view. A crop
  /// recognised with a clear margin is right far more often than one that could be either
  /// (the default mission's calibration crops, CVFH: 96 % at 1.2 or more, 52 % from 1.05 to 1.2).
  std::vector<Band> bands;
  std::string source;  ///< where it came from, for the report

  /// The matrix for a view recognised with `margin`: its band's (the first band's below
  /// them all), P without bands.
  const Matrix& forMargin(double margin) const;
};

/// Row-normalised counts with one added to every cell (Laplace's rule, as
/// ConfusionMatrix::observationModel does): counts[i][j] = observations of true class i+1
/// recognised as j+1.
using ClassCounts = std::array<std::array<int, 6>, 6>;
ObservationModel::Matrix probabilitiesFromCounts(const ClassCounts& counts);
ObservationModel observationModelFromCounts(const ClassCounts& counts, const std::string& source);
/// P(Z, B | X) from counts per band: one added to every cell of every band, each true class's
/// row normalised over all the bands together.
std::vector<ObservationModel::Matrix> jointProbabilitiesFromCounts(
    const std::vector<ClassCounts>& per_band);

/// Reads `pipescan confusion`'s observation-<d>.json (keys class_ids and P) or a closed loop's
/// crop-measured model (the same keys, and optionally `bands`: min_margin, views and P each).
/// Throws core::InputError naming the file and the key.
ObservationModel loadObservationModel(const std::filesystem::path& file);

/// The model's matrices as loadObservationModel reads them: P, and bands when it has them.
nlohmann::json observationModelJson(const ObservationModel& model);

/// Writes the model in the format loadObservationModel reads, atomically.
void writeObservationModel(const ObservationModel& model, const std::string& descriptor,
                           const std::filesystem::path& file);

}  // namespace pipescan::recognition
