#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "pipescan/core/Image.hpp"
#include "pipescan/core/Progress.hpp"
#include "pipescan/recognition/database/Classifier.hpp"
#include "pipescan/recognition/database/ViewDatabase.hpp"

namespace pipescan::recognition {

struct ConfusionConfig {
  double noise_m = 0.00625;  ///< Gaussian noise added to each test point, per axis (§5.2)
  /// The same noise added to the database views (the paper's noise-matched SYN experiments).
  bool match_noise = true;
  /// Test views and database at one preprocessing and descriptor setting (§5.2: the same
  /// resolution for both); confusionDefaults() scales the database's own to a resolution.
  PreprocessConfig preprocess;
  DescriptorConfig descriptors;
  int views_per_class = 100;    ///< test views of every class
  double min_distance_m = 2.0;  ///< test viewpoints: sensor distance range (working range)
  double max_distance_m = 3.5;
  double min_angle_to_database_rad = 0.035;  ///< no test viewpoint within 2 deg of a database one
  std::uint64_t seed = 1;                    ///< viewpoints, distances and noise
  int k = 1;                                 ///< nearest views that vote
};

/// Mean of the per-class recalls (rows: true class, square), percent, over the rows with
/// observations; 0 when there are none.
double meanRecallPercent(const std::vector<std::vector<int>>& counts);

/// The database's preprocessing and descriptor settings carried to `resolution_m`.
ConfusionConfig confusionDefaults(const ViewDatabase& db, double resolution_m);

/// Rows: true class; columns: recognised class; both in the database's class order.
struct ConfusionMatrix {
  DescriptorType descriptor = DescriptorType::kCvfh;
  std::vector<ObjectClass> classes;
  std::vector<std::vector<int>> counts;
  double noise_m = 0.0;
  double resolution_m = 0.0;
  int views_per_class = 0;
  int redrawn = 0;  ///< test views that could not be described and were drawn again

  std::vector<std::vector<double>> percent() const;  ///< each row sums to 100
  /// Mean recall, percent, over the classes present (rows with observations); a class never
  /// observed is left out rather than counted as 0 %.
  double meanDiagonal() const;
  /// P(Z = j | X = i) for the Bayesian filter (§3.2): row-normalised counts with one added to
  /// every cell, so that no observation is impossible.
  std::vector<std::vector<double>> observationModel() const;
};

/// Classifies `views_per_class` test views of every database class, rendered by `renderer`
/// from random viewpoints (never the database's) at random distances, with Gaussian noise, at
/// the config's preprocessing, with every descriptor in `types` (the same test views for all).
/// The database is described again when its settings differ or noise is matched.
std::vector<ConfusionMatrix> computeConfusion(const ViewDatabase& db, const ViewRenderer& renderer,
                                              const std::vector<DescriptorType>& types,
                                              const ConfusionConfig& config = {},
                                              core::Progress& progress = core::Progress::silent());

/// The paper's Table 3 'SYN' rows (percent, columns classes 1..6) of a descriptor, for the
/// classes it reports (1, 2, 3, 5, 6); empty for VFH and ESF.
std::vector<std::pair<int, std::vector<double>>> paperSyntheticRows(DescriptorType type);

/// Writes `confusion-<d>.json` (keys descriptor, classes, counts, percent, noise, resolution,
/// views_per_class), `confusion-<d>.csv`, `observation-<d>.json` (P(Z|X)) and
/// `confusion-<d>.png` (a heatmap like the paper's Figure 13) into `dir`, atomically.
void writeConfusion(const ConfusionMatrix& matrix, const std::filesystem::path& dir);

/// The matrix as text, with the paper's SYN rows of the same descriptor beside it.
std::string confusionTable(const ConfusionMatrix& matrix);

/// A heatmap of the percentages, classes by name, numbers in the cells.
core::Image renderConfusion(const ConfusionMatrix& matrix);

/// Any class-by-class percentage table as that heatmap (rows true class, columns recognised
/// class; a NaN row is a class never observed): `notes[0]` under the title, the rest below.
core::Image renderHeatmap(const std::string& title, const std::vector<std::string>& notes,
                          const std::vector<ObjectClass>& classes,
                          const std::vector<std::vector<double>>& percent);

/// One setting of a sweep and the mean recall of each descriptor there.
struct SweepResult {
  double noise_m = 0.0;
  double resolution_m = 0.0;
  std::vector<ConfusionMatrix> matrices;
};
/// Mean recall against noise, one line per descriptor and resolution.
core::Image renderRecallPlot(const std::vector<SweepResult>& sweep);

}  // namespace pipescan::recognition
