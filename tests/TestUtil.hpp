#pragma once

#include <filesystem>
#include <string>

namespace pipescan::test {

/// A fresh empty folder under the build tree's temp, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Result of running the pipescan executable.
struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

/// Runs `pipescan <args>` (args pasted into a shell command line).
RunResult runPipescan(const std::string& args);

std::string readText(const std::filesystem::path& path);

inline std::filesystem::path sourceDir() {
  return PIPESCAN_SOURCE_DIR;
}

}  // namespace pipescan::test
