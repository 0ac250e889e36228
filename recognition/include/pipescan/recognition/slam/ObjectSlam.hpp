#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "pipescan/recognition/slam/OdometryNoise.hpp"
#include "pipescan/recognition/slam/PoseGraph.hpp"
#include "pipescan/recognition/tracking/ObjectTracking.hpp"

namespace pipescan::recognition {

/// Object-based SLAM (§7): IJCBB's association against the map as the graph predicts it, the
/// graph solved after every scan, and once in full at the end.
struct SlamConfig {
  PoseGraphConfig graph;
  NavigationNoise navigation;
  IjcbbConfig ijcbb;  ///< Eq. 2 and the rotation check; max_offset_m is set per scan (below)
  /// An object's location in one scan errs by about 2 cm (median) and 5 cm at the 90th
  /// percentile: 1-sigma at the scanner, m ...
  double observation_sigma_m = 0.025;
  /// ... growing with range (the crop's share of the object shrinks), m per m.
  double observation_sigma_per_m = 0.01;
  /// IJCBB's gate: this many sigmas of the predicted position's uncertainty (the odometry's
  /// since the last scan the map placed, and one observation's) ...
  double gate_sigmas = 4.0;
  double min_gate_m = 0.3;  ///< ... never tighter than this (objects are >= 0.3 m apart), m
  double max_gate_m = 3.0;  ///< ... nor wider, m
  /// Observations IJCBB left out join the nearest free track this close, m (as tracking's).
  double rejoin_gate_m = 0.15;
  /// A pairing whose factor's whitened squared residual exceeds this after the solve is
  /// undone (chi-square, 3 dof, 99.9 %).
  double reject_chi2 = 16.27;
  /// Scan nodes this many scans back and more are held while a scan is added (a sliding
  /// window; objects stay free); 0 frees every scan.
  int window_scans = 12;
  /// The DVL's constant bias as a node of the graph (prior: the navigation's dvl_bias_mps per
  /// axis): where the structure is out of view for many scans, dead reckoning's drift is mostly
  /// this bias times the time, and the scans on either side of the gap measure it.
  bool estimate_velocity_bias = true;
};

struct SlamResult {
  TrackingResult tracking;  ///< T_map_scanner: the solved graph's; tracks: its objects
  std::vector<Eigen::Vector3d> position_sigma_m;  ///< per scan, map x y z (empty: not computed)
  int pairings_undone = 0;  ///< pairings IJCBB made that the solved graph rejected
  int solver_iterations = 0;
  Eigen::Vector3d velocity_bias_mps = Eigen::Vector3d::Zero();  ///< scanner frame, estimated
};

/// Runs the SLAM over the scans in order. ScanObjects' t_s and dvl_lost_s give the odometry's
/// covariance; the first scan's navigation pose anchors the map.
SlamResult runObjectSlam(const std::vector<ScanObjects>& scans, const SlamConfig& config = {});

}  // namespace pipescan::recognition
