#include "pipescan/core/Paths.hpp"

#include <cstdlib>

namespace pipescan::core {

std::filesystem::path dataDir() {
  if (const char* env = std::getenv("PIPESCAN_DATA_DIR"); env && *env) return env;
  const std::filesystem::path source = PIPESCAN_SOURCE_DATA_DIR;
  if (std::filesystem::exists(source / "models" / "catalog.json")) return source;
  return PIPESCAN_INSTALL_DATA_DIR;
}

}  // namespace pipescan::core
