#pragma once

// The frozen benchmark (benchmark/README.md): every structure of a split run in every sensing
// track as a closed loop, through the Snakemake workflow (workflow/benchmark.smk), and scored
// end to end with 95 % intervals over structures.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/core/Progress.hpp"
#include "pipescan/sim/scene/RandomScene.hpp"

namespace pipescan::experiment {

/// One structure of a split: a `scene random` seed with its generator settings, or a
/// hand-written scene, with the missions the tracks fly around it.
struct BenchmarkStructure {
  std::string name;                              ///< unique in the split: the cells' names
  std::uint64_t seed = 1;                        ///< the generator's and the mission's seed
  std::optional<sim::RandomSceneConfig> random;  ///< set: generated; else `scene`
  std::filesystem::path scene;                   ///< a hand-written scene YAML
  /// A mission folder (`pipescan mission`'s, or a recording `pipescan import rosbag` made) run
  /// as it is in every track: the track's profile and water shape only the view database and
  /// the calibration. Without ground truth its cells are listed, not scored.
  std::filesystem::path mission;
  std::filesystem::path orbit;   ///< the orbit mission (tracks clear, realistic)
  std::filesystem::path survey;  ///< the lawnmower mission (track survey)
};

struct BenchmarkSplit {
  std::string name;  ///< dev or test
  std::filesystem::path file;
  std::vector<BenchmarkStructure> structures;
};

/// A sensing track: which mission of each structure, the scanner and the water.
struct BenchmarkTrack {
  std::string name;
  std::string mission;            ///< orbit or survey
  std::filesystem::path profile;  ///< scanner profile; empty: the paper's device
  std::filesystem::path water;    ///< water file replacing the scenes'; empty: the scene's own
};

/// Reads a split file (benchmark/dev.yaml, ...); throws core::InputError naming the file, line
/// and key for a duplicate name or seed, an unknown key or a missing file.
BenchmarkSplit loadBenchmarkSplit(const std::filesystem::path& file);
/// Reads benchmark/tracks.yaml the same way.
std::vector<BenchmarkTrack> loadBenchmarkTracks(const std::filesystem::path& file);

struct BenchmarkOptions {
  std::string split = "dev";  ///< dev, test, or a split file of one's own
  std::string track = "all";  ///< clear, realistic, survey or all
  std::filesystem::path out;
  int structures = 0;              ///< only the split's first N structures; 0: all
  int scans = 0;                   ///< only each mission's first N scans; 0: all
  std::string executor = "local";  ///< local or slurm (workflow/profiles)
  int cores = 2;                   ///< local: cells run side by side up to this many cores
  std::uint64_t seed = 1;          ///< the calibration's and the bootstrap's seed
  int calibration_structures = 5;  ///< per track, as `pipescan calibrate`
  int calibration_scans = 30;
  std::filesystem::path pipescan;  ///< the command the workflow's rules call
  /// NAME=COMMAND each: classifiers of every crop beside the descriptors, as closed-loop's
  /// --classifier-cmd (calibrated per track, scored in every cell).
  std::vector<std::string> classifier_commands;
  double classifier_timeout_s = 30;  ///< seconds per crop
  /// What classifies the crops in every cell, as closed-loop's --descriptor (all, or a list
  /// with pointnet, the learned classifier).
  std::string descriptor = "all";
  std::filesystem::path network;  ///< pointnet's weights; empty: the shipped ones
  bool quiet = false;
};

/// One cell's figures as results.csv holds them.
struct BenchmarkCell {
  std::string track, structure;
  bool ok = false;
  std::string failure;                                 ///< the log's last lines when !ok
  std::vector<std::pair<std::string, double>> values;  ///< named figures, results.csv's columns
  std::vector<std::string> slots;  ///< its descriptors and classifiers (cvfh, ourcvfh, ...)
  bool scored = true;  ///< false: a mission without ground truth (values: what it estimated)
  /// Counts the pooled figures and their intervals are made of, by name.
  std::vector<std::pair<std::string, std::pair<double, double>>> counts;  ///< (numerator, denom)
};

struct BenchmarkResult {
  std::vector<BenchmarkCell> cells;
  int failed = 0;
};

/// Validates the options, the split and the tracks (exit-2 errors, nothing written), prepares
/// the structures, runs the workflow (resuming what a killed run left), then writes
/// DIR/results.csv, DIR/summary.csv, DIR/report.md and DIR/times.csv.
BenchmarkResult runBenchmark(const BenchmarkOptions& options, core::Progress& progress);

/// results.csv, summary.csv and report.md from cells already read (bootstrap from `seed`).
void writeBenchmarkReport(const BenchmarkOptions& options, const BenchmarkSplit& split,
                          const std::vector<BenchmarkTrack>& tracks, const BenchmarkResult& result);

/// A cell's figures read from its closed loop's metrics.json.
BenchmarkCell readBenchmarkCell(const std::filesystem::path& metrics_json, std::string track,
                                std::string structure);

}  // namespace pipescan::experiment
