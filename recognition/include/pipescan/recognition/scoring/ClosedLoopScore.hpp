#pragma once

#include <array>
#include <vector>

#include "pipescan/recognition/estimation/ObjectEstimation.hpp"
#include "pipescan/recognition/tracking/ObjectTracking.hpp"

namespace pipescan::recognition {

/// One method's classes scored over observations: every detected object
/// of every scan, matched to its true object; false detections count against the class they
/// were given.
struct ClassScores {
  std::array<std::array<int, 6>, 6> counts{};  ///< [true-1][given-1]
  std::array<int, 6> unrecognised{};           ///< per true class: no class given (0)
  std::array<int, 6> false_as{};               ///< false detections given each class
  int observations = 0;                        ///< matched observations
  int false_detections = 0;
  // Table 6, per class one-vs-rest over all observations (matched and false).
  std::array<bool, 6> present{};  ///< the class has matched observations
  std::array<double, 6> accuracy{}, recall{}, precision{};
  /// Table 5: the mean recall over the classes present, percent; Table 6's averages.
  double mean_recall_percent = 0, mean_accuracy = 0, mean_precision = 0;
};

/// Scores `given[scan][object]` against the observations' truth.
ClassScores scoreClasses(const std::vector<std::vector<Observation>>& scans,
                         const std::vector<std::vector<int>>& given);

/// Observations of true objects by range (the object's distance from the scanner in its own
/// scan) and how many of them a method gave their true class.
struct RangeBin {
  double from_m = 0, to_m = 0;  ///< [from, to); the last bin's `to_m` is infinity
  int observations = 0, correct = 0;
};

/// Bins `given[scan][object]` by range, edges in metres ({2, 3} makes [0,2), [2,3), [3,inf)).
std::vector<RangeBin> scoreByRange(const std::vector<std::vector<Observation>>& scans,
                                   const std::vector<std::vector<int>>& given,
                                   const std::vector<double>& edges_m);

/// A true object in a scan's view, from the scan's ground truth.
struct TrueSighting {
  int instance = 0, class_id = 0;  ///< class 1..6
  std::size_t points = 0;          ///< its points in the scan
};

/// End-to-end recognition: over every true object in view with enough points, whether the
/// pipeline detected it and whether the method gave its detection the true class at that
/// scan. A missed object counts as wrong, where the paper's average recognition (Table 5)
/// counts the detected ones only.
struct EndToEndScores {
  int min_points = 0;  ///< an object counts in view from this many points
  std::array<int, 6> in_view{}, detected{}, correct{};  ///< per true class (index class - 1)
  int sightings = 0, detections = 0, right = 0;         ///< over every class
  double detection_recall = 0;                          ///< detections / sightings
  double recognition = 0;                               ///< right / sightings
  double mean_class_recognition = 0;  ///< mean over the classes in view of right / in view
};

/// `in_view[scan]` from the sidecars; `given[scan][candidate]` a method's classes.
EndToEndScores scoreEndToEnd(const std::vector<std::vector<Observation>>& scans,
                             const std::vector<std::vector<int>>& given,
                             const std::vector<std::vector<TrueSighting>>& in_view, int min_points);

/// How well an association tracked the objects.
struct TrackingScores {
  /// Pairings between consecutive scans: observations of true objects in scans k-1 and k put
  /// in one track, and those of them that are one object.
  int pairings = 0, pairings_correct = 0;
  /// Pairings between consecutive scans that involve a false detection: never right.
  int pairings_with_false = 0;
  /// pairings_correct over every pairing made, those with false detections included.
  double pairing_precision_all = 0;
  /// Object pairs seen (and matched) in both scans k-1 and k: the pairings there are to make.
  int pairings_possible = 0;
  double pairing_precision = 0, pairing_recall = 0;
  int tracks = 0;
  /// Share of the matched observations that belong to their track's most common object.
  double purity = 0;
  /// Tracks per true object (1: never fragmented), mean over the objects observed.
  double fragmentation = 0;
  /// Median and largest position error of the scans as the method placed them, m (against
  /// the true scanner poses, the first scan aligned).
  double median_position_error_m = 0, max_position_error_m = 0;
  /// Loop closures: an observation of a true object joining a track last observed
  /// `loop_gap_scans` or more scans before (the object was out of view meanwhile), and those
  /// where the track's last observation was another object or a false detection.
  int loop_closures = 0, loop_closures_wrong = 0;
};

/// `T_world_scanner_true` per scan; the map frame is aligned to the world by the first scan.
TrackingScores scoreTracking(const std::vector<std::vector<Observation>>& scans,
                             const TrackingResult& tracking,
                             const std::vector<Eigen::Isometry3d>& T_world_scanner_true,
                             int loop_gap_scans = 5);

}  // namespace pipescan::recognition
