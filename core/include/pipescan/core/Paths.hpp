#pragma once

#include <filesystem>

namespace pipescan::core {

/// Folder holding models/ and scenes/: $PIPESCAN_DATA_DIR if set, else the source tree this
/// binary was built from (when it still exists), else the installed share/pipescan.
std::filesystem::path dataDir();

}  // namespace pipescan::core
