#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "pipescan/core/Image.hpp"
#include "pipescan/recognition/scoring/ClosedLoopScore.hpp"

namespace pipescan::experiment {

/// One method's result in one cell (a closed loop's headline set-up, one descriptor).
struct SweepMethod {
  double average_percent = 0;                   ///< Table 5: mean recall over classes present
  double mean_precision = 0;                    ///< Table 6's average precision
  std::array<std::array<int, 6>, 6> counts{};   ///< [true-1][given-1]
  std::array<int, 6> unrecognised{};            ///< per true class: given no class
  std::vector<recognition::RangeBin> by_range;  ///< observations and correct ones by range
};

/// One descriptor of a cell: descriptor, Bayesian and semantic.
struct SweepDescriptor {
  std::string name;  ///< "cvfh", "ourcvfh"
  std::array<SweepMethod, 3> methods;
};

/// One cell of a sweep: a `pipescan closed-loop` output folder.
struct SweepCell {
  std::string name;                             ///< the folder's own name
  std::map<std::string, std::string> settings;  ///< metrics.json `settings`
  int scans = 0, observations = 0, false_detections = 0;
  /// IJCBB's and ICNN's tracking: pairing precision, purity, fragmentation.
  std::array<double, 3> ijcbb{}, icnn{};
  std::string headline_setup;
  std::vector<SweepDescriptor> descriptors;  ///< of the headline set-up, in metrics.json's order
};

/// Reads DIR/metrics.json of every cell folder. Throws core::InputError naming the file when
/// one is missing, is not a closed loop's metrics, or when two cells have one name. The cells
/// come back sorted by name (digit runs compared as numbers), whatever the order given.
std::vector<SweepCell> readSweepCells(const std::vector<std::filesystem::path>& cell_dirs);

/// The settings columns of the merged table, in order (metrics.json `settings` keys).
const std::vector<std::string>& sweepSettingColumns();

/// table.csv: one row a cell, its settings, then the tracking and every descriptor and
/// method's average recognition (empty where a cell did not run that descriptor).
std::string sweepTableCsv(const std::vector<SweepCell>& cells);
/// by-range.csv and by-class.csv: the counts the plots pool, one row per cell, descriptor,
/// method and bin (or class).
std::string sweepRangeCsv(const std::vector<SweepCell>& cells);
std::string sweepClassCsv(const std::vector<SweepCell>& cells);

/// The merge's figures, pooled over the cells.
core::Image renderSweepMethods(const std::vector<SweepCell>& cells);
core::Image renderSweepNoise(const std::vector<SweepCell>& cells);
core::Image renderSweepRange(const std::vector<SweepCell>& cells);
core::Image renderSweepClasses(const std::vector<SweepCell>& cells);

struct SweepMergeConfig {
  std::string title = "Sweep";  ///< the report's first line
};

/// Writes OUT/table.csv, by-range.csv, by-class.csv, report.md and the PNG figures, each
/// atomically: the same bytes for the same cells, whatever order or executor made them.
void writeSweepMerge(const std::vector<SweepCell>& cells, const std::filesystem::path& out,
                     const SweepMergeConfig& config = {});

}  // namespace pipescan::experiment
