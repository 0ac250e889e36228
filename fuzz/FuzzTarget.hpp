#pragma once

// What every fuzz target holds to: bad input ends in core::InputError (exit 2 and one line in
// the command), never in a crash, a hang, another exception or unbounded memory. Any other
// exception escapes to abort(): libFuzzer (or the replay runner) reports it as a finding.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "pipescan/core/Error.hpp"

namespace pipescan::fuzz {

/// A scratch folder of this process (removed by nobody: the fuzzer's runs reuse it).
inline const std::filesystem::path& scratchDir() {
  static const std::filesystem::path dir = [] {
    const auto d =
        std::filesystem::temp_directory_path() / ("pipescan-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes `bytes` to `name` in the scratch folder; returns its path.
inline std::filesystem::path scratchFile(const std::string& name, std::string_view bytes) {
  const auto path = scratchDir() / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), bytes.size());
  return path;
}

/// Runs `parse` and accepts success or core::InputError; anything else propagates (a finding).
template <typename F>
void expectInputErrorOrSuccess(F&& parse) {
  try {
    parse();
  } catch (const core::InputError&) {
  }
}

/// Splits a fuzz input at the first "\n---8<---\n" (two files in one input).
inline std::pair<std::string_view, std::string_view> splitInput(std::string_view input) {
  constexpr std::string_view kCut = "\n---8<---\n";
  const std::size_t at = input.find(kCut);
  if (at == std::string_view::npos) return {input, {}};
  return {input.substr(0, at), input.substr(at + kCut.size())};
}

}  // namespace pipescan::fuzz
