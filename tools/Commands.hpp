#pragma once

// The subcommands, in the order `pipescan --help` lists them. Those that need PCL (every PCD
// read or written, the recognition stack) are built into a module, libpipescan-commands.so,
// that the command loads only when one of them runs: PCL's libraries cost ~150 ms of dynamic
// loading, and `pipescan --version`, `--help`, `scene` and `models` need none of it.

#include <CLI/CLI.hpp>
#include <cstring>

namespace pipescan::tools {

struct CommandInfo {
  const char* name;
  const char* description;
  bool in_module;  ///< registered by libpipescan-commands.so
};

inline constexpr CommandInfo kCommands[] = {
    {"models", "The CAD of the six PVC objects: generate, check", false},
    {"scene", "Pipe-structure scenes: check, random, export, render", false},
    {"scan", "Simulate one scan of the galvo laser scanner: labelled PCD with ground truth", true},
    {"mission", "Scan a structure along an AUV trajectory with navigation errors (resumable)",
     true},
    {"views", "Build a recognition database: partial views of every model and their descriptors",
     true},
    {"dataset",
     "Training crops for a learned classifier: the scan pipeline's crops of simulated missions "
     "around random structures, each with its true class, and a data card (resumable)",
     true},
    {"confusion", "Synthetic confusion matrices: random test views classified against a database",
     true},
    {"recognize",
     "Run the scan pipeline (planes, pipes, semantic segmentation, recognition of every crop) on "
     "a scan or a mission, scored against the labels when the scans carry them",
     true},
    {"closed-loop",
     "Simulate a mission, recognise every scan, track the objects (IJCBB), estimate their "
     "classes (Bayesian, semantic) and score it all against the ground truth (resumable)",
     true},
    {"calibrate",
     "Measure the improved set-up's P(Z|X) on crops of random structures, for closed loops to "
     "share (--calibration)",
     true},
    {"benchmark",
     "The frozen benchmark: every structure of a split in every sensing track, scored end to "
     "end, with intervals over structures (resumable)",
     true},
    {"merge",
     "Merge closed-loop runs (a sweep's cells) into one table, plots and a report, the same "
     "bytes whatever order they ran in",
     true},
    {"export", "Export a mission for other tools: rosbag (ROS 1 bag of clouds, odometry, tf)",
     true},
    {"import",
     "Import a recorded mission: rosbag (ROS 1 bag of clouds with odometry or tf) as a mission "
     "folder without ground truth",
     true},
    {"bench", "Benchmarks with figures to report", true},
};

/// The description of subcommand `name` (one table for the command and the module).
inline const char* commandDescription(const char* name) {
  for (const CommandInfo& c : kCommands)
    if (std::strcmp(c.name, name) == 0) return c.description;
  return "";
}

/// The module's entry point: registers every subcommand with in_module set, in table order.
using RegisterModuleCommands = void (*)(CLI::App* app);
inline constexpr const char* kModuleEntryPoint = "pipescan_register_module_commands";
inline constexpr const char* kModuleFile = "libpipescan-commands.so";

}  // namespace pipescan::tools
