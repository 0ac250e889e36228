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
/// of their own, so never the structure being scored), recognised with the same database as
/// `base`; `kept` says which views the banded model counts.
CropModels cropModels(const recognition::ViewDatabase& db, const ClosedLoopExperiment& experiment,
                      const recognition::RecognizeJob& base,
                      const recognition::EstimationConfig& kept, const sim::ScannerProfile& profile,
                      const std::filesystem::path& dir, core::Progress& progress);

/// The mission's scanning as the experiment's scanner settings ask.
sim::MissionConfig missionConfig(const ClosedLoopExperiment& experiment, std::uint64_t seed);

}  // namespace pipescan::experiment
