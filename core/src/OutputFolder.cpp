#include "pipescan/core/OutputFolder.hpp"

#include <cinttypes>
#include <cstdio>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"

namespace pipescan::core {
namespace {

namespace fs = std::filesystem;

// A killed run leaves its temporaries (AtomicFile names them <file>.tmp-<pid>).
void removeStaleTemporaries(const fs::path& dir) {
  if (!fs::is_directory(dir)) return;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename().string().find(".tmp-") != std::string::npos)
      fs::remove(entry.path());
}

}  // namespace

std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex64(std::uint64_t value) {
  char buffer[24];
  std::snprintf(buffer, sizeof buffer, "%016" PRIx64, value);
  return buffer;
}

void claimOutputFolder(const fs::path& dir, const std::string& key, const std::string& key_file,
                       std::initializer_list<const char*> subdirs) {
  const fs::path key_path = dir / key_file;
  if (fs::exists(key_path)) {
    std::string held = readFile(key_path);
    while (!held.empty() && (held.back() == '\n' || held.back() == '\r')) held.pop_back();
    if (held != key)
      throw InputError(
          "holds the output of a different job (other inputs, seed or options); choose "
          "another output folder or remove it",
          dir.string());
  } else if (fs::exists(dir) && (!fs::is_directory(dir) || !fs::is_empty(dir))) {
    throw InputError("is not an empty folder and holds no output of this kind; choose another",
                     dir.string());
  }
  writeFileAtomic(key_path, key + "\n");
  removeStaleTemporaries(dir);
  for (const char* sub : subdirs) {
    fs::create_directories(dir / sub);
    removeStaleTemporaries(dir / sub);
  }
}

}  // namespace pipescan::core
