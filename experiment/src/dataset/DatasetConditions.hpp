#pragma once

// What one structure of a crop dataset is seen in: drawn from the dataset's seed, so that the
// training set spans what a test may bring (domain randomisation) and is remade bit for bit.

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipescan/experiment/CropDataset.hpp"
#include "pipescan/sim/mission/Mission.hpp"
#include "pipescan/sim/scanner/ScannerProfile.hpp"
#include "pipescan/sim/scene/RandomScene.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::experiment {

struct DatasetConditions {
  std::uint64_t structure_seed = 0;
  sim::RandomSceneConfig scene;
  std::string profile;  ///< a shipped profile under sim/profiles/ ("" the paper's scanner)
  double noise_scale = 1.0;
  bool own_water = true;  ///< true: the scene's own (the tank's) water, `water` unused
  sim::Water water;
  double radius_x_m = 3.2, radius_y_m = 2.8;  ///< the orbit's half-axes
  double height_min_m = 1.9, height_max_m = 2.3;
  double tilt_deg = 25;          ///< the scanner's mount below the horizontal
  double start_angle_deg = -90;  ///< where the orbit starts
  int stations = 30;
  std::uint64_t mission_seed = 1;
};

/// Structure `structure_seed`'s conditions: drawn from (config.seed, structure_seed) when
/// config.randomise, else the calibration's (default scene, scanner, water and orbit).
DatasetConditions drawConditions(const CropDatasetConfig& config, std::uint64_t structure_seed);

/// The structure (its scene YAML written to here/scene.yaml) in the conditions' water.
sim::Scene conditionsScene(const DatasetConditions& c, const std::filesystem::path& models,
                           const std::filesystem::path& here);
/// The orbit (its YAML written to here/orbit.yaml).
sim::MissionSpec conditionsOrbit(const DatasetConditions& c, const std::filesystem::path& here);
sim::MissionConfig conditionsMissionConfig(const DatasetConditions& c,
                                           const CropDatasetConfig& config);
sim::ScannerProfile conditionsProfile(const DatasetConditions& c);
nlohmann::json conditionsJson(const DatasetConditions& c);

/// The model catalog's bytes (a dataset of other models is another dataset).
std::string modelsFingerprint(const std::filesystem::path& models);

/// card.json and card.md: the settings, every structure's conditions and crops, the counts
/// per class, and the command that remakes it.
void writeDataCard(const std::filesystem::path& out, const nlohmann::json& settings,
                   const std::vector<nlohmann::json>& structures, const CropDatasetResult& result);

}  // namespace pipescan::experiment
