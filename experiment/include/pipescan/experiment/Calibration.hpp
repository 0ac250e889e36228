#pragma once

// The observation models P(Z|X) of the closed loop's set-ups: the paper's, from isolated views
// (Table 3), and ours, measured on the scan pipeline's own crops of random structures.

#include <filesystem>
#include <vector>

#include "pipescan/core/Progress.hpp"
#include "pipescan/experiment/ClosedLoopExperiment.hpp"
#include "pipescan/recognition/database/ViewDatabase.hpp"
#include "pipescan/recognition/estimation/ObservationModel.hpp"
#include "pipescan/recognition/scan/RecognizeJob.hpp"
#include "pipescan/sim/mission/Mission.hpp"
#include "pipescan/sim/scanner/ScannerProfile.hpp"

namespace pipescan::experiment {

/// DIR/<prefix><descriptor>.json for each descriptor, in order.
std::vector<recognition::ObservationModel> loadObservationModels(
    const std::filesystem::path& dir, const std::vector<recognition::DescriptorType>& types,
    const std::string& prefix);
/// The same by name (descriptors' and classifiers' alike).
std::vector<recognition::ObservationModel> loadObservationModels(
    const std::filesystem::path& dir, const std::vector<std::string>& names,
    const std::string& prefix);
/// The names of a pipeline's answers per crop: its descriptors', then its classifiers'.
std::vector<std::string> pipelineSlots(const std::vector<recognition::DescriptorType>& types,
                                       const std::vector<std::string>& classifiers);

/// The isolated-view SYN matrices of `db` (the paper's P(Z|X)), computed once into `dir`.
std::vector<recognition::ObservationModel> syntheticModels(
    const recognition::ViewDatabase& db, const ClosedLoopExperiment& experiment,
    const std::vector<recognition::DescriptorType>& types, const sim::ScannerProfile& profile,
    const std::filesystem::path& dir, core::Progress& progress);

struct CropModels {
  std::vector<recognition::ObservationModel> every_view;  ///< every described crop
  std::vector<recognition::ObservationModel> banded;      ///< kept crops, per margin band
};

/// P(Z|X) measured on the pipeline's own crops, from missions around random structures (seeds
/// of their own), recognised with the same database as `base`; `kept` says which views the
/// banded model counts. Writes the models and DIR/calibration.json (the database's key, each
/// structure's hash); throws core::InputError when a calibration structure has the hash
/// `scored_hash` (structureHash() of the structure being scored; "" to skip the check).
CropModels cropModels(const recognition::ViewDatabase& db, const ClosedLoopExperiment& experiment,
                      const recognition::RecognizeJob& base,
                      const recognition::EstimationConfig& kept, const sim::ScannerProfile& profile,
                      const std::filesystem::path& dir, const std::string& scored_hash,
                      core::Progress& progress);

/// Throws core::InputError when one of the structures cropModels() would calibrate on has the
/// hash `scored_hash`: checked before anything is written.
void refuseCalibrationOfScored(const ClosedLoopExperiment& experiment,
                               const std::string& scored_hash);

/// The crop models a `pipescan calibrate` folder holds; throws core::InputError naming the file
/// when they were measured with another database or on the structure being scored.
CropModels loadCalibration(const std::filesystem::path& dir, const recognition::ViewDatabase& db,
                           const std::vector<std::string>& slots, const std::string& scored_hash);

/// The views the improved set-up's banded model counts (§5.4.4's rejection, Table 4 groups).
recognition::EstimationConfig keptViews(const ImprovedSetup& improved);

/// The mission's scanning as the experiment's scanner settings ask.
sim::MissionConfig missionConfig(const ClosedLoopExperiment& experiment, std::uint64_t seed);

}  // namespace pipescan::experiment
