#include "pipescan/core/JsonFile.hpp"

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"

namespace pipescan::core {

nlohmann::json readJsonFile(const std::filesystem::path& file) {
  try {
    return nlohmann::json::parse(readFile(file));
  } catch (const nlohmann::json::exception& e) {
    // A syntax error, or a number too large for a double (out_of_range 406).
    throw InputError(str("not valid JSON: ", e.what()), file.string());
  }
}

}  // namespace pipescan::core
