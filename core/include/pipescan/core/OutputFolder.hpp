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

/// Takes `dir` for a resumable job whose inputs have the fingerprint `key`: creates it, or
/// accepts it when it holds the same job's `key_file` (a resumed run), and removes temporaries a
/// killed run left in it (`*.tmp-*`, also in `subdirs`). Throws InputError naming `dir` when it
/// holds another job's output or other files.
void claimOutputFolder(const std::filesystem::path& dir, const std::string& key,
                       const std::string& key_file, std::initializer_list<const char*> subdirs);

}  // namespace pipescan::core
