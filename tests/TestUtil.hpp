#pragma once

#include <filesystem>
#include <map>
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
/// The same with environment assignments first (`env` is e.g. "A=1 B=2"). A run ended by a
/// signal has exit_code -1.
RunResult runPipescanWithEnv(const std::string& env, const std::string& args);

std::string readText(const std::filesystem::path& path);

/// Every regular file under `dir` by its relative path, with its bytes.
std::map<std::string, std::string> folderBytes(const std::filesystem::path& dir);
/// gtest expectations that two folders hold the same files with the same bytes.
void expectSameFolders(const std::filesystem::path& a, const std::filesystem::path& b);

inline std::filesystem::path sourceDir() {
  return PIPESCAN_SOURCE_DIR;
}

}  // namespace pipescan::test
