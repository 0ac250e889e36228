#pragma once

// Helpers of the commands that run the scan pipeline (in libpipescan-commands.so only).

#include <filesystem>
#include <string>
#include <vector>

#include "pipescan/recognition/scan/RecognizeJob.hpp"

namespace pipescan::experiment {

/// The scans of `input`, a PCD file (with its sidecar, when there is one) or a mission folder;
/// throws core::InputError naming it otherwise, or when the mission lists no scans.
std::vector<recognition::ScanInput> scanInputs(const std::filesystem::path& input);
/// `--descriptor cvfh|ourcvfh|all` of the scan pipeline's commands (all: CVFH and OUR-CVFH).
std::vector<recognition::DescriptorType> pipelineDescriptors(const std::string& name);

}  // namespace pipescan::experiment
