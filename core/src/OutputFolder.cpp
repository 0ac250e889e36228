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

// Whether `dir` holds nothing but what a run killed before it wrote its key leaves: AtomicFile
// temporaries (the key's own among them).
bool onlyTemporaries(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename().string().find(".tmp-") == std::string::npos) return false;
  return true;
}

}  // namespace

FileFingerprint fingerprint(const fs::path& file) {
  const std::string bytes = readFile(file, std::uintmax_t(1) << 32);
  return {bytes.size(), hex64(fnv1a(bytes))};
}

bool matchesRecord(const fs::path& file, std::uintmax_t bytes, const std::string& fnv1a_hex) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec) || fs::file_size(file, ec) != bytes || ec) return false;
  try {
    return fingerprint(file).fnv1a == fnv1a_hex;
  } catch (const std::exception&) {
    return false;
  }
}

std::string outputPathProblem(const fs::path& path, OutputKind kind) {
  if (path.empty()) return "is empty";
  if (path.native().size() > 4095) return "is longer than the 4095 bytes a path may have";
  for (const fs::path& part : path)
    if (part.native().size() > 255)
      return str("has a name of ", part.native().size(), " bytes ('", part.native().substr(0, 24),
                 "...'); a name may have 255");
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(path, ec);
  const bool is_folder = kind == OutputKind::kFolder;
  switch (status.type()) {
    case fs::file_type::not_found:
      break;
    case fs::file_type::directory:
      if (!is_folder) return "is a folder; give a file name";
      return {};
    case fs::file_type::regular:
      if (is_folder) return "is a file; give a folder";
      return {};
    case fs::file_type::symlink: {
      const fs::file_status target = fs::status(path, ec);
      if (target.type() == fs::file_type::not_found) return "is a dangling symbolic link";
      if (target.type() != (is_folder ? fs::file_type::directory : fs::file_type::regular))
        return str("is a symbolic link to something not a ", is_folder ? "folder" : "file");
      return {};
    }
    default:
      return "is a device, a pipe or a socket, which pipescan never replaces";
  }
  // It does not exist yet: its nearest existing ancestor must be a folder.
  for (fs::path up = path.parent_path(); !up.empty(); up = up.parent_path()) {
    const fs::file_status s = fs::status(up, ec);
    if (s.type() == fs::file_type::not_found) {
      if (up == up.parent_path()) break;
      continue;
    }
    if (s.type() != fs::file_type::directory)
      return str("is under ", up.string(), ", not a folder");
    break;
  }
  return {};
}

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
  } else if (fs::exists(dir) && (!fs::is_directory(dir) || !onlyTemporaries(dir))) {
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
