#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/core/ScanSidecar.hpp"
#include "pipescan/recognition/database/ViewDatabase.hpp"
#include "pipescan/recognition/estimation/ObjectEstimation.hpp"
#include "pipescan/recognition/scoring/ClosedLoopScore.hpp"
#include "pipescan/recognition/scoring/ScanEvaluation.hpp"
#include "pipescan/recognition/scoring/TrajectoryScore.hpp"
#include "pipescan/recognition/scoring/TwinScore.hpp"
#include "pipescan/recognition/slam/ObjectSlam.hpp"
#include "pipescan/recognition/tracking/ObjectTracking.hpp"
#include "pipescan/recognition/twin/StructureTwin.hpp"

namespace pipescan::experiment {

/// One way of turning the descriptors' answers into classes: the observation model of each
/// descriptor and which views count.
struct EstimationSetup {
  std::string name;         ///< "paper", "crop model", ...
  std::string description;  ///< one line for the report
  std::vector<recognition::ObservationModel>
      models;  ///< per descriptor of the closed loop, in its order
  recognition::EstimationConfig estimation;
};

/// The closed loop over a mission already through `pipescan recognize`: tracking,
/// Bayesian and semantic estimation, scored against the sidecars' ground truth.
struct ClosedLoopJob {
  std::vector<core::MissionScan> scans;  ///< the mission's scans (sidecars carry the truth)
  /// false for a mission without ground truth (imported from a recording): everything is
  /// estimated and written (classes per track, the map, the trajectory, the twin), nothing
  /// scored.
  bool ground_truth = true;
  std::filesystem::path recognize_dir;  ///< runRecognize's folder for those scans
  /// The mission's navigation.csv, for the DVL's losses of bottom lock between scans (the
  /// SLAM's odometry widens over them); empty: the DVL counted locked throughout.
  std::filesystem::path navigation;
  std::vector<recognition::DescriptorType> descriptors;
  /// Classifiers from outside (recognition::CropClassifier's names), after the descriptors in
  /// every per-descriptor list ("slots"): their answers are in the recognize JSON by name.
  std::vector<std::string> classifiers;
  std::vector<recognition::ObjectClass> classes;  ///< names for the report, ids 1..6
  recognition::Association association =
      recognition::Association::kIjcbb;  ///< feeds the estimation
  recognition::TrackingConfig tracking;
  recognition::SlamConfig slam;         ///< the object SLAM's (its navigation noise: the mission's)
  std::vector<EstimationSetup> setups;  ///< each scored; the last is the headline
  std::filesystem::path out;            ///< metrics.json, report.md, figures
  std::string title;                    ///< the report's first line
  std::vector<std::string> notes;       ///< lines the report prints under the title
  /// What the run was (scene, seed, noise scale, ...): metrics.json's `settings`;
  /// `pipescan merge` makes them a sweep table's columns.
  std::vector<std::pair<std::string, std::string>> settings;
  /// A true object counts in a scan's view from this many of its points (end-to-end scores).
  int min_points_in_view = 200;
  /// Range bins of metrics.json's `by_range`, m.
  std::vector<double> range_edges_m = {2.0, 2.5, 3.0, 3.5, 4.0};
  /// The database's models (buildModelClouds); empty: no poses, no rebuilt structure.
  std::vector<recognition::ModelCloud> models;
  recognition::TwinConfig twin;
  recognition::TwinEnvironment environment;  ///< the rebuilt scene's tank and water
  std::optional<recognition::TrueStructure>
      truth;  ///< the structure as built, to score the twin against
  recognition::TwinScoreConfig twin_scoring;
  /// Checks a scene file ("" when it validates, else why): the simulator's scene check,
  /// plugged in by tools/ (recognition cannot load scenes).
  std::function<std::string(const std::filesystem::path&)> check_scene;
};

struct MethodScores {
  recognition::ClassScores descriptor, bayesian, semantic;
  /// Per method (descriptor, Bayesian, semantic): observations and correct ones by range.
  std::array<std::vector<recognition::RangeBin>, 3> by_range;
  /// Per method: every true object in view counted, a missed one as wrong.
  std::array<recognition::EndToEndScores, 3> end_to_end;
};

struct ClosedLoopResult {
  bool scored = true;  ///< false without ground truth: no scores, tracking_scores empty
  /// With truth: observations of true objects; without: every detection.
  int scans = 0, observations = 0, false_detections = 0;
  std::vector<std::string> setups;  ///< the set-ups' names, in the job's order
  /// Per association: IJCBB, ICNN, truth, SLAM (kAssociations' order).
  std::vector<recognition::TrackingResult> tracking;
  std::vector<recognition::TrackingScores> tracking_scores;
  /// The scans' placement against the truth: dead reckoning, IJCBB's chained transforms, SLAM.
  std::vector<std::pair<std::string, recognition::TrajectoryErrors>> trajectories;
  std::vector<Eigen::Vector3d> slam_position_sigma_m;  ///< per scan, the graph's covariance
  int slam_pairings_undone = 0;
  double slam_seconds = 0;  ///< the SLAM's wall-clock time (for the stage times only)
  /// [setup][descriptor]
  std::vector<std::vector<MethodScores>> scores;
  /// Per true object and descriptor of the headline setup: the semantic class of the track
  /// holding most of its observations at the mission's end (0 when never observed).
  std::vector<std::pair<int, int>> objects;   ///< (instance, true class)
  std::vector<std::vector<int>> final_class;  ///< [descriptor][object]
  /// [descriptor][track of the headline association]: the semantic class of its last
  /// observation (with or without ground truth).
  std::vector<std::vector<int>> track_class;
  /// The true objects in view (min_points_in_view or more) in at least one scan: the objects
  /// a mission's end is scored over (one never detected is wrong).
  std::vector<std::pair<int, int>> objects_in_view;  ///< (instance, true class)
  /// Per descriptor: the rebuilt structure, its check ("" valid) and its scores.
  std::vector<recognition::StructureTwin> twins;
  std::vector<std::string> twin_check;
  std::vector<std::optional<recognition::TwinScores>> twin_scores;
  /// Per descriptor and class (index class-1): observations posed with their true class,
  /// median position error (m) and angle error (rad, modulo symmetry) against the sidecars.
  std::vector<std::array<std::array<double, 3>, 6>> observation_pose_errors;
};

/// Reads one scan's observations from its recognize JSON (the pipeline's candidates, with the
/// truth from the evaluation when the scan was labelled). Throws core::InputError naming the
/// file.
std::vector<recognition::Observation> readObservations(
    const std::filesystem::path& recognition_json,
    const std::vector<recognition::DescriptorType>& descriptors);
/// The same by name: descriptors' ("cvfh") and classifiers' alike, in the order given.
std::vector<recognition::Observation> readObservations(
    const std::filesystem::path& recognition_json, const std::vector<std::string>& names);

/// The job's descriptors then classifiers ("slots"): their count, and each one's key ("cvfh",
/// "mine") and title ("CVFH", "mine").
std::size_t slotCount(const ClosedLoopJob& job);
std::string slotName(const ClosedLoopJob& job, std::size_t slot);
std::string slotTitle(const ClosedLoopJob& job, std::size_t slot);
std::vector<std::string> slotNames(const ClosedLoopJob& job);

/// Runs the job and writes DIR/metrics.json, DIR/report.md and the figures (Figures 12 to 14)
/// atomically; the same bytes for the same inputs.
ClosedLoopResult runClosedLoop(const ClosedLoopJob& job);

/// The paper's figures the report stands beside: Table 5 (average recognition, percent) and
/// Table 6 (accuracy, recall, precision of classes 1, 2, 3, 5, 6 and their average).
struct PaperRow {
  double average_percent = 0;
  std::array<std::array<double, 3>, 6> per_class{};  ///< [class-1] accuracy, recall, precision
  std::array<double, 3> average{};
};
/// method: 0 descriptor, 1 Bayesian, 2 semantic; empty rows for VFH and ESF.
PaperRow paperRow(recognition::DescriptorType descriptor, int method);

}  // namespace pipescan::experiment
