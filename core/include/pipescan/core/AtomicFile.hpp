#pragma once

#include <cstdint>
#include <filesystem>
#include <initializer_list>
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

/// Writes `bytes` to `path` atomically, creating parent directories. Every write is checked:
/// a full disk throws std::runtime_error "<path>: cannot write (No space left on device)" and
/// leaves neither the temporary nor anything under `path`.
void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes);
/// The same with the file's bytes in pieces, written one after the other.
void writeFileAtomic(const std::filesystem::path& path,
                     std::initializer_list<std::string_view> pieces);

/// Largest text input we read whole (scene, profile, trajectory, catalog, JSON, glTF): far above
/// any real one, low enough that a wrong path (a disk image, /dev/zero) is refused, not read.
inline constexpr std::uintmax_t kMaxInputBytes = std::uintmax_t(256) << 20;

/// Throws InputError naming `path` unless it is a regular file (symbolic links followed) of at
/// most `max_bytes`: a folder, a device, a pipe or a socket is refused before any reader (ours,
/// PCL's, assimp's) can loop on it or read it without end. Returns the file's size.
std::uintmax_t checkInputFile(const std::filesystem::path& path,
                              std::uintmax_t max_bytes = kMaxInputBytes);

/// Reads a whole file (checked by checkInputFile first); throws InputError naming the file if it
/// cannot be read.
std::string readFile(const std::filesystem::path& path, std::uintmax_t max_bytes = kMaxInputBytes);

}  // namespace pipescan::core
