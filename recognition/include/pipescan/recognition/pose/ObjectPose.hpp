#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "pipescan/recognition/pose/ModelCloud.hpp"

namespace pipescan::recognition {

/// Pose of one crop: first guesses from the pipes that enter the object and from
/// the matched database view, refined by PCL's ICP of the crop against the model.
struct PoseConfig {
  /// A crop is posed for this many classes: those the descriptors gave, then the next ones of
  /// the first descriptor's ranking (a track's final class is often not the one a single view
  /// was given: CVFH alone is right for 55 to 69 % of the crops).
  int classes = 2;
  double voxel_m = 0.008;         ///< the crop is thinned to this leaf before ICP, m
  double coarse_voxel_m = 0.012;  ///< ... and to this one for the coarse runs, m
  int roll_seeds = 8;             ///< turns tried about an axis the guesses leave free
  /// Two pipes are matched to two ports when their angle agrees within this, rad.
  double pair_angle_tolerance_rad = 0.35;
  int coarse_seeds = 4;             ///< guesses (best first) that get a coarse ICP
  int coarse_iterations = 12;       ///< ICP iterations of a coarse run
  double coarse_distance_m = 0.03;  ///< its correspondences at most this far apart, m
  int fine_iterations = 30;         ///< ICP iterations of the final run on the best
  double fine_distance_m = 0.012;   ///< its correspondence distance, m
  double inlier_m = 0.006;          ///< a crop point within this of the model is explained, m
  /// A pose whose port axes miss a connected pipe by more than this pays for it, rad.
  double pipe_angle_rad = 0.3;
};

/// What is known of a crop besides its points (sensor frame).
struct PoseQuery {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  ///< the segmentation's object location
  /// True when `position` is the pipes' intersection (the model origin), else a free end's.
  bool at_intersection = false;
  std::vector<Eigen::Vector3f> pipe_directions;  ///< unit, from the object along each pipe
  /// Each pipe's extremity at the object (where a port's socket face is), parallel to the above.
  std::vector<Eigen::Vector3f> pipe_ends;
  /// The matched database view's T_sensor_object (its roll about the line of sight is free:
  /// CVFH does not see it).
  std::optional<Eigen::Isometry3d> view_guess;
};

struct ObjectPose {
  int class_id = 0;
  Eigen::Isometry3d T_sensor_object = Eigen::Isometry3d::Identity();
  double rms_m = 0;           ///< RMS distance of the explained crop points to the model, m
  double overlap = 0;         ///< share of the crop points within inlier_m of the model
  double pipe_angle_rad = 0;  ///< worst angle between a connected pipe and the nearest port axis
  int seeds = 0;              ///< first guesses tried
};

/// Estimates the pose of `model` that explains `crop` (sensor frame). Throws core::InputError
/// when the crop has fewer than 10 points.
ObjectPose estimatePose(const Points& crop, const PoseQuery& query, const ModelCloud& model,
                        const PoseConfig& config = {});

/// How well a pose explains a crop: the crop points' distances to the model posed there.
struct PoseFit {
  double rms_m = 0, overlap = 0;
};
PoseFit poseFit(const Points& crop, const Eigen::Isometry3d& T_sensor_object,
                const ModelCloud& model, double inlier_m);

}  // namespace pipescan::recognition
