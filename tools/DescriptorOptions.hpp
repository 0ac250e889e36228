#pragma once

// `--descriptor` and `--network` of the commands that run the scan pipeline (module only).

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

namespace pipescan::tools {

/// Adds `--descriptor LIST` (cvfh, ourcvfh, pointnet, all; comma-separated) and `--network
/// FILE` (the learned classifier's weights). `closed_loop`: the list must hold cvfh or
/// ourcvfh.
void addDescriptorOptions(CLI::App* cmd, std::string& descriptor, std::filesystem::path& network,
                          bool closed_loop);

}  // namespace pipescan::tools
