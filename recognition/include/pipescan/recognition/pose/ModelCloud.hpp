#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "pipescan/recognition/database/ViewDatabase.hpp"

namespace pipescan::recognition {

/// The rotations that leave a model's shape as it was: poses that differ by one of them are
/// the same pose (a tee turned half a turn about its branch).
struct ModelSymmetry {
  /// Proper rotations S of the model frame with shape(S p) = shape(p); the identity first.
  std::vector<Eigen::Matrix3d> rotations = {Eigen::Matrix3d::Identity()};
  /// A solid of revolution: any turn about this model-frame axis (through the origin) too.
  std::optional<Eigen::Vector3d> axis;
};

/// The angle between two orientations of one model (R_world_object), modulo its symmetry, rad.
double symmetricAngle(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b,
                      const ModelSymmetry& symmetry);

/// The orientation equivalent to R_b under the symmetry that is nearest R_a.
Eigen::Matrix3d nearestEquivalent(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b,
                                  const ModelSymmetry& symmetry);

struct ModelCloudConfig {
  double voxel_m = 0.004;  ///< the merged views are thinned to this leaf, m
  /// A rotation is a symmetry when 90 % of the turned points lie this close to the model, m.
  /// Measured (90th percentiles): the symmetric turns 1.1 to 1.2 mm on ideal views and 3.5 to
  /// 4.9 mm on the scanner's views cut like crops (noise, uneven cut edges); the turns that
  /// are no symmetry (a lever, a handle, a branch moved) 27 to 96 mm.
  double symmetry_tolerance_m = 0.01;
  double port_tolerance_m = 0.005;  ///< ... and every port lands this close to a port, m
  /// The model's KD-tree answers with a neighbour within (1 + this) times the nearest one's
  /// distance (FLANN's approximate search): ICP's far correspondences cost most and matter least.
  float search_epsilon = 0.5f;
};

class ModelSearch;  // the model's KD-tree (PCL, kept out of this header)

/// A class's shape as the database knows it: every view brought into the model frame
/// (T_object_sensor of each view) and merged. Recognition needs no CAD: the views are the model.
struct ModelCloud {
  int class_id = 0;
  Points points;  ///< model frame, m
  std::vector<ObjectPort> ports;
  ModelSymmetry symmetry;
  std::shared_ptr<const ModelSearch> search;  ///< built once, shared by every thread
};

/// One model per class of the database, from its stored view clouds, with its symmetries
/// found by turning the model through the 24 rotations that map the frame's axes onto
/// themselves (and about each port axis, for solids of revolution). Throws core::InputError
/// naming a view file that cannot be read.
std::vector<ModelCloud> buildModelClouds(const ViewDatabase& db,
                                         const ModelCloudConfig& config = {});

/// The model from `views` (sensor-frame points with T_sensor_object each) and `ports`.
ModelCloud modelCloudFromViews(int class_id, const std::vector<ViewRenderer::View>& views,
                               const std::vector<ObjectPort>& ports,
                               const ModelCloudConfig& config = {});

/// The 24 proper rotations that permute the axes (with signs).
const std::vector<Eigen::Matrix3d>& axisRotations();

}  // namespace pipescan::recognition
