#pragma once

// The closed-loop experiment end to end: a mission simulated around a structure, every scan
// through the scan pipeline, the objects tracked, their classes estimated and all of it scored
// against the ground truth. `pipescan closed-loop` and `pipescan.closed_loop()` parse their
// options into a ClosedLoopExperiment and call runClosedLoopExperiment().

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "pipescan/core/Paths.hpp"
#include "pipescan/core/Progress.hpp"
#include "pipescan/experiment/ClosedLoop.hpp"
#include "pipescan/recognition/scan/CropClassifier.hpp"

namespace pipescan::experiment {

/// The scanner as the mission runs it (the `scan` and `mission` commands' options).
struct ScannerSettings {
  std::filesystem::path profile;         ///< profile YAML; empty: the built-in (paper's) device
  std::string reconstruction = "exact";  ///< exact or pinhole: how 3D points are triangulated
  double noise_scale = 1.0;              ///< multiplies every noise source of the scanner, >= 0
  std::string deskew = "none";           ///< none, navigation or truth: how a scan's lines join
};

/// The paper's set-up (§5.1, §5.3): the database holds ideal views of the CAD models and P(Z|X)
/// is the isolated-view SYN confusion matrix (Table 3).
struct PaperSetup {
  std::vector<double> view_distances_m = {2.75};  ///< one ring of database views per distance, m
  double confusion_resolution_m = 0.007;          ///< voxel size of the SYN test views, m
};

/// Our set-up: database views rendered by the scanner model and cut like the pipeline's crops,
/// P(Z|X) measured on crops of random structures, unrecognisable views left out (§5.4.4).
struct ImprovedSetup {
  /// A crop's descriptor changes with range and a mission sees its objects from 2 to 4 m: one
  /// ring of views at each end and in the middle of the confusion matrices' 2 to 3.5 m.
  std::vector<double> view_distances_m = {2.0, 2.75, 3.5};
  int calibration_structures = 5;  ///< random structures whose crops give P(Z|X), 1 to 20
  int calibration_scans = 30;      ///< scans of the orbit around each, 1 to 1000
  /// The descriptor's margin (second-best over best chi-square distance) from which a view
  /// counts as sure: P(Z|X) is measured per band, under and from it.
  double sure_margin = 1.2;
  /// Seed of the calibration structures (1000 * seed + 1, ...); 0: the experiment's seed.
  std::uint64_t calibration_seed = 0;
  int min_group_observations = 2;  ///< a Table 4 group restricts a track once seen this often
  double min_group_share = 0.4;    ///< ... and in this share of the track's observations
};

struct ClosedLoopExperiment {
  std::filesystem::path scene;       ///< scene YAML; empty: the test structure and mission
  std::filesystem::path trajectory;  ///< mission YAML; empty: the default (see sceneFiles())
  std::filesystem::path out;         ///< output folder (a killed run resumes into it)
  /// An existing mission folder (`pipescan mission`'s, or `pipescan import rosbag`'s without
  /// ground truth) run instead of simulating one. `scene` then only gives the true structure
  /// the twin is scored against, and `trajectory` the navigation noise the SLAM assumes; a
  /// simulated folder's own scene and trajectory are used when they still exist unchanged.
  std::filesystem::path mission;
  std::filesystem::path db;         ///< a view database to use; empty: built into out
  std::filesystem::path confusion;  ///< a folder of SYN observation-<d>.json; empty: computed
  std::filesystem::path models = core::dataDir() / "models";  ///< model catalog folder
  std::filesystem::path twin;  ///< also copy the first descriptor's rebuilt scene here
  /// A water file (`water:` with the scene format's keys) replacing the scene's water and the
  /// calibration structures'; empty: each scene's own.
  std::filesystem::path water;
  /// improved: a `pipescan calibrate` folder whose crop models to use; empty: measured into
  /// the output folder.
  std::filesystem::path calibration;
  ScannerSettings scanner;
  std::string descriptor = "all";  ///< cvfh, ourcvfh or all (both)
  /// Classifiers of crops from outside (Python functions, a command), run beside the
  /// descriptors on every crop and calibrated like them (improved set-up only).
  std::vector<recognition::CropClassifier> classifiers;
  std::string association = "slam";  ///< what feeds the estimation: ijcbb, icnn, truth or slam
  std::string setup = "improved";    ///< paper or improved
  PaperSetup paper;
  ImprovedSetup improved;
  int max_scans = -1;      ///< only the mission's first N scans; -1: all
  bool png = false;        ///< also a picture per scan (the paper's Figure 6)
  std::uint64_t seed = 1;  ///< every random draw derives from it
  int threads = 0;         ///< worker threads, 0: all cores
};

/// Throws core::InputError naming the setting and its allowed values when one is out of range.
void validateExperiment(const ClosedLoopExperiment& experiment);

/// The scene and mission files the experiment runs (its defaults filled in).
std::pair<std::filesystem::path, std::filesystem::path> sceneFiles(
    const ClosedLoopExperiment& experiment);

/// Seconds per stage of a run, in order (never written into data files).
using StageTimes = std::vector<std::pair<std::string, double>>;

/// Validates, then runs every stage into experiment.out: the view database, the mission, the
/// scan pipeline, the observation models, then runClosedLoop(). The same bytes for the same
/// settings, whatever the thread count; a killed run resumes. `times`, when given, gets each
/// stage's seconds.
ClosedLoopResult runClosedLoopExperiment(const ClosedLoopExperiment& experiment,
                                         core::Progress& progress, StageTimes* times = nullptr);

/// `pipescan calibrate`: the improved set-up's crop models measured into experiment.out (the
/// view database given, or built there), for closed loops to share through `calibration`.
void runCalibration(const ClosedLoopExperiment& experiment, core::Progress& progress);

/// The run's headline lines as `pipescan closed-loop` prints them.
std::string closedLoopSummary(const ClosedLoopExperiment& experiment,
                              const ClosedLoopResult& result);

}  // namespace pipescan::experiment
