#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace pipescan::core {

/// 64-bit FNV-1a of some bytes: a stable fingerprint of a job's inputs (not for security).
std::uint64_t fnv1a(std::string_view bytes);
/// 16 lower-case hex digits.
std::string hex64(std::uint64_t value);

/// A file's size and FNV-1a of its bytes, as a resumed job checks what a killed one left.
struct FileFingerprint {
  std::uintmax_t bytes = 0;
  std::string fnv1a;  ///< hex64 of the bytes
};
FileFingerprint fingerprint(const std::filesystem::path& file);
/// Whether `file` is a regular file with exactly the `bytes` and `fnv1a` recorded for it when
/// it was written; false for anything else (missing, short, damaged), never throws.
bool matchesRecord(const std::filesystem::path& file, std::uintmax_t bytes,
                   const std::string& fnv1a);

/// What an output path names.
enum class OutputKind { kFile, kFolder };

/// Why `path` cannot be an output of `kind`, or "" when it can: an over-long name, a path
/// under a regular file, an existing folder where a file goes (or the reverse), and anything
/// that is neither (a device, a pipe, a socket), which is never replaced. Permissions and free
/// space are left to the write itself (an environment failure, not bad input).
std::string outputPathProblem(const std::filesystem::path& path, OutputKind kind);

/// Takes `dir` for a resumable job whose inputs have the fingerprint `key`: creates it, or
/// accepts it when it holds the same job's `key_file` (a resumed run), and removes temporaries a
/// killed run left in it (`*.tmp-*`, also in `subdirs`). Throws InputError naming `dir` when it
/// holds another job's output or other files.
void claimOutputFolder(const std::filesystem::path& dir, const std::string& key,
                       const std::string& key_file, std::initializer_list<const char*> subdirs);

}  // namespace pipescan::core
