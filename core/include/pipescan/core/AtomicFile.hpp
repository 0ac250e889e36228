#pragma once

#include <filesystem>
#include <string_view>

namespace pipescan::core {

/// Writes a file so that readers see either the old file, or the complete new one, never a
/// half-written one: the writer fills `tempPath()` and `commit()` renames it onto `path()`.
/// Destroying an uncommitted AtomicFile removes the temporary (an error path writes nothing).
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// Sibling of path() in the same directory (rename is only atomic within a file system).
  const std::filesystem::path& tempPath() const { return temp_; }
  /// Renames the temporary onto path(); throws std::runtime_error if the temporary is missing.
  void commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

/// Writes `bytes` to `path` atomically, creating parent directories.
void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes);

/// Reads a whole file; throws InputError naming the file if it cannot be read.
std::string readFile(const std::filesystem::path& path);

}  // namespace pipescan::core
