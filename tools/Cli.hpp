#pragma once

// Conventions shared by every subcommand: --quiet, --seed, --threads, progress on stderr.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pipescan/core/Parallel.hpp"
#include "pipescan/core/Progress.hpp"
#include "pipescan/sim/scanner/Scanner.hpp"
#include "pipescan/sim/scanner/ScannerModel.hpp"
#include "pipescan/sim/scanner/ScannerProfile.hpp"

namespace pipescan::tools {

struct CommonOptions {
  bool quiet = false;      ///< no progress lines
  std::uint64_t seed = 1;  ///< every random draw derives from it
  int threads = 0;         ///< worker threads, 0 = all cores
};

/// Input checks at parsing, so the error names the option: a regular file within the input size
/// limit (core::checkInputFile), or an existing folder.
CLI::Validator inputFile();
/// The same without the size limit: a recording (a ROS bag) may hold gigabytes, read in pieces.
CLI::Validator largeInputFile();
CLI::Validator inputFolder();
CLI::Validator inputFileOrFolder();
/// `--out` and `--png` checks (core::outputPathProblem): refused at parsing, before any work.
CLI::Validator outputFile();
CLI::Validator outputFolder();
/// Run once every subcommand is registered: every FLOAT option of the tree must be finite and
/// within +-1e6 (with the option's name in the message), whatever its own range check says.
void hardenOptions(CLI::App& app);

void addQuietOption(CLI::App* app, CommonOptions& options);
void addSeedOption(CLI::App* app, CommonOptions& options);
void addThreadsOption(CLI::App* app, CommonOptions& options);

/// The scanner's options shared by `scan` and `mission`.
struct ScannerOptions {
  std::filesystem::path profile;  ///< profile YAML; empty: the built-in (paper's) device
  std::string reconstruction = "exact";
  double noise_scale = 1.0;  ///< multiplies every scanner noise source
};
void addScannerOptions(CLI::App* app, ScannerOptions& options);
/// --profile alone (a YAML file, or a shipped profile by name).
void addProfileOption(CLI::App* app, ScannerOptions& options);
/// The profile named by --profile (validated), or the built-in one.
sim::ScannerProfile scannerProfile(const ScannerOptions& options);
/// --deskew none|navigation|truth: how a mission assembles each scan's lines.
void addDeskewOption(CLI::App* app, std::string& deskew);

/// A progress line on stderr, shown only when stderr is a terminal and --quiet is off.
std::unique_ptr<core::Progress> makeProgress(const CommonOptions& options, std::string label,
                                             std::size_t total);

/// Each subcommand file registers itself on the root app.
void registerModelsCommand(CLI::App& app);
void registerSceneCommand(CLI::App& app);
void registerScanCommand(CLI::App& app);
void registerMissionCommand(CLI::App& app);
void registerViewsCommand(CLI::App& app);
void registerDatasetCommand(CLI::App& app);
void registerConfusionCommand(CLI::App& app);
void registerRecognizeCommand(CLI::App& app);
void registerMergeCommand(CLI::App& app);
void registerExportCommand(CLI::App& app);
void registerImportCommand(CLI::App& app);
void registerClosedLoopCommand(CLI::App& app);
/// closed-loop, then calibrate (the P(Z|X) closed loops can share).
void registerCalibrationCommands(CLI::App& app);
void registerBenchmarkCommand(CLI::App& app);

/// Seconds per stage of a run, in order.
using StageTimes = std::vector<std::pair<std::string, double>>;
/// `pipescan closed-loop --out OUT` with every default, timed stage by stage (the benchmark);
/// with `db` and `calibration` (another run's folders) the warm run a sweep makes.
StageTimes timeDefaultClosedLoop(const std::filesystem::path& out, int threads,
                                 const std::filesystem::path& db = {},
                                 const std::filesystem::path& calibration = {});
void registerBenchCommand(CLI::App& app);

}  // namespace pipescan::tools
