#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

namespace pipescan::core {

/// A JSON file's contents; throws InputError naming the file when it cannot be read or is not
/// valid JSON.
nlohmann::json readJsonFile(const std::filesystem::path& file);

}  // namespace pipescan::core
