#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "pipescan/recognition/pose/ModelCloud.hpp"

namespace pipescan::recognition {

struct TrackPoseConfig {
  double min_overlap = 0.6;          ///< a pose explaining less of its crop is left out
  double max_rms_m = 0.005;          ///< ... and one whose explained points lie farther, m
  double max_pipe_angle_rad = 0.35;  ///< ... and one whose ports miss a connected pipe, rad
  /// Poses within these of the pose most others agree with are fused (the rest: another
  /// symmetric-looking fit, a wrong crop).
  double inlier_distance_m = 0.03;
  double inlier_angle_rad = 0.26;
};

/// One observation's pose in the map frame and how well it fitted its crop.
struct MapPose {
  Eigen::Isometry3d T_map_object = Eigen::Isometry3d::Identity();
  double rms_m = 0, overlap = 0, pipe_angle_rad = 0;
};

struct FusedPose {
  bool valid = false;
  Eigen::Isometry3d T_map_object = Eigen::Isometry3d::Identity();
  int candidates = 0;            ///< poses that passed the fit tests
  int used = 0;                  ///< ... and agreed with the consensus
  double position_spread_m = 0;  ///< RMS distance of the used poses from the fused one, m
  double angle_spread_rad = 0;   ///< RMS angle (modulo the symmetry), rad
};

/// Fuses a track's poses: the pose most others agree with (distance and angle
/// modulo the model's symmetry), then the mean of those that agree, each first turned to its
/// symmetric equivalent nearest the consensus. Invalid when no pose passes the fit tests.
FusedPose fuseTrackPose(const std::vector<MapPose>& poses, const ModelSymmetry& symmetry,
                        const TrackPoseConfig& config = {});

/// The rotation nearest the mean of `rotations` (the chordal L2 mean, by Eigen's SVD).
Eigen::Matrix3d meanRotation(const std::vector<Eigen::Matrix3d>& rotations);

}  // namespace pipescan::recognition
