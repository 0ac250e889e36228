#pragma once

// `pipescan dataset`: the learned classifier's training set, the scan pipeline's own crops of
// simulated missions around random structures, each with its true class (docs/learned.md).

#include <array>
#include <cstdint>
#include <filesystem>

#include "pipescan/core/Paths.hpp"
#include "pipescan/core/Progress.hpp"
#include "pipescan/recognition/network/CropNetworkInput.hpp"

namespace pipescan::experiment {

/// The seeds a dataset draws its structures from start here: far from the benchmark's splits
/// (dev 11 to 31, test 5001 onward) and the calibration's (1000 x a run's seed + 1 to 20).
inline constexpr std::uint64_t kFirstDatasetSeed = 100001;

struct CropDatasetConfig {
  std::filesystem::path out;
  std::filesystem::path models = core::dataDir() / "models";  ///< model catalog folder
  std::uint64_t first_seed = kFirstDatasetSeed;  ///< structure k is random structure first + k
  int structures = 60;                           ///< random structures, one mission each
  int scans = 20;                                ///< scans of each structure's orbit
  /// Draw each structure's scanner, water, noise scale and orbit (false: the paper's scanner in
  /// the scene's water on the random-orbit mission, as calibration sees them).
  bool randomise = true;
  std::uint64_t seed = 1;              ///< the conditions' draws and the missions' noise
  double min_purity = 0.5;             ///< a crop counts as its object's when this share is
  bool keep_scans = false;             ///< keep each structure's mission folder (the scans)
  recognition::CropInputConfig input;  ///< how crops become the network's input
};

struct CropDatasetResult {
  int structures = 0;                      ///< with crops written (a failed draw is skipped)
  int skipped = 0;                         ///< draws the scene generator or the mission refused
  int reused = 0;                          ///< finished by a killed run already
  std::size_t crops = 0;                   ///< every row, false detections (class 0) included
  std::array<std::size_t, 7> per_class{};  ///< rows per class id 0..6
};

/// Builds the dataset into `config.out`: per structure, structure-<seed>/crops.f32 (float32
/// little-endian, crops x points x 3, each crop in its CropFrame), crops.labels (uint8, crops x
/// points: each point's core::Label, for per-point tasks), crops.csv (one row per crop: its
/// truth, its object's true pose in the scanner frame, the range it was seen at) and
/// conditions.json (what it was seen in); then card.json and card.md (the data card). Same
/// bytes for the same config whatever the thread count; a killed run resumes with the
/// structures it finished, and a longer run extends a shorter one's folder. Throws
/// core::InputError for a bad config or a folder that holds another job's output.
CropDatasetResult buildCropDataset(const CropDatasetConfig& config,
                                   core::Progress& progress = core::Progress::silent());

}  // namespace pipescan::experiment
