#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "pipescan/core/Connectivity.hpp"
#include "pipescan/recognition/estimation/ClassEstimation.hpp"
#include "pipescan/recognition/tracking/ObjectTracking.hpp"

namespace pipescan::recognition {

/// One object candidate of one scan as the closed loop sees it: what the pipeline said, and
/// (for scoring only) what it truly is.
struct Observation {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< scanner frame, m
  core::Connectivity group = core::Connectivity::kOneOrNone;
  std::size_t prepared_points = 0;  ///< crop points after the database's preprocessing
  std::vector<int> described;       ///< per descriptor: recognised class id, 0 if not described
  /// Per descriptor: the second-best class's distance over the best's (1: no margin).
  std::vector<double> margin;
  std::vector<int> pipes;  ///< the scan's pipes that enter it (indices into the scan's list)
  /// The crop's pose (T_scanner_object) for each class the descriptors gave it.
  struct Pose {
    int class_id = 0;
    Eigen::Isometry3d T_scanner_object = Eigen::Isometry3d::Identity();
    double rms_m = 0, overlap = 0, pipe_angle_rad = 0;
  };
  std::vector<Pose> poses;
  int instance = -1;  ///< truth: the object it is, -1 a false detection
  int class_id = 0;   ///< truth: its class, 0 for a false detection
};

/// Which observations update a track's posterior. The paper (§5.4.4) asks for views that
/// cannot be recognised to be left out; off, every described view counts (the paper's run).
struct EstimationConfig {
  bool reject = false;
  std::size_t min_prepared_points = 150;  ///< fewer points than this: too little to describe
  /// The second-best class must be this much farther than the best (chi-square distances):
  /// below it the view could be either.
  double min_margin = 1.05;
  /// A Table 4 group restricts a track's classes once seen this many times and in this share
  /// of the track's observations. 1 and 0 are Algorithm 5 as written; with the segmentation's
  /// errors (a Ball-Valve seen with 3 pipes in 18 % of the default mission's crops, a 3-Way
  /// with 2 collinear in 14 %) one wrong sighting locks an object out of its class for good.
  int min_group_observations = 1;
  double min_group_share = 0.0;
  /// With `reject`: a track none of whose views has counted yet gives the view's own
  /// descriptor class (the semantic estimate only where its groups allow it), not "no
  /// estimate". Off: 0 until a view counts.
  bool descriptor_until_kept = true;
  /// Consecutive views of one object from nearly one direction repeat one partial view and
  /// its error; Algorithm 4 multiplies them in as if independent. From this angle between a
  /// view's line of sight and the nearest of those its track has counted, a view weighs 1,
  /// under it the angle over this (its log-likelihood so scaled), deg; 0: every view weighs 1.
  double novel_view_deg = 0.0;
};

/// Per observation ([scan][object]) the class each method gives it: the descriptor alone, and
/// the track's Bayesian (Algorithm 4) and semantic (Algorithm 5) estimates once the
/// observation has been added. 0: no estimate yet.
struct EstimatedClasses {
  std::vector<std::vector<int>> descriptor, bayesian, semantic;
  std::vector<std::vector<char>> used;  ///< whether the observation updated its track
};

/// P(Z|X) of descriptor `d` counted on observations of known class (the crops of
/// calibration missions), over the views `config` lets count (Laplace's rule as
/// observationModelFromCounts). With `band_margins` (ascending, each above the first band's
/// start: the rejection's min_margin, or 1 without it) the model also holds one P(Z|X) per
/// margin band, the estimation reading each view's from its band.
ObservationModel measureObservationModel(const std::vector<std::vector<Observation>>& scans,
                                         std::size_t d, const EstimationConfig& config,
                                         const std::vector<double>& band_margins,
                                         const std::string& source);

/// Runs the estimation of descriptor `d` over the scans in order, tracks from `tracking`.
EstimatedClasses estimateClasses(const std::vector<std::vector<Observation>>& scans,
                                 const TrackingResult& tracking, std::size_t d,
                                 const ObservationModel& model,
                                 const EstimationConfig& config = {});

}  // namespace pipescan::recognition
