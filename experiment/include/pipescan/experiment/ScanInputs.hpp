#pragma once

// Helpers of the commands that run the scan pipeline (in libpipescan-commands.so only).

#include <filesystem>
#include <string>
#include <vector>

#include "pipescan/recognition/network/CropNetwork.hpp"
#include "pipescan/recognition/scan/RecognizeJob.hpp"

namespace pipescan::experiment {

/// The scans of `input`, a PCD file (with its sidecar, when there is one) or a mission folder;
/// throws core::InputError naming it otherwise, or when the mission lists no scans.
std::vector<recognition::ScanInput> scanInputs(const std::filesystem::path& input);
/// `--descriptor` of the scan pipeline's commands: a comma-separated list of cvfh, ourcvfh,
/// pointnet (the learned classifier) and all (CVFH and OUR-CVFH). Its database descriptors, in
/// the list's order (pointnet is not one).
std::vector<recognition::DescriptorType> pipelineDescriptors(const std::string& list);
/// Why `list` is not a --descriptor value, or "". `need_geometric`: it must hold cvfh or
/// ourcvfh (a closed loop poses and rebuilds with the database's views).
std::string descriptorListProblem(const std::string& list, bool need_geometric);
/// The learned classifier when `list` names pointnet, with the weights in `network_file`
/// (empty: the shipped ones); throws core::InputError naming a bad weights file.
std::vector<recognition::CropClassifier> descriptorClassifiers(
    const std::string& list, const std::filesystem::path& network_file);

}  // namespace pipescan::experiment
