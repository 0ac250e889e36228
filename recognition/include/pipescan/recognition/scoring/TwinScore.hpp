#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "pipescan/recognition/twin/StructureTwin.hpp"

namespace pipescan::recognition {

/// The structure as built (the simulator's scene; tools/ fills it in).
struct TrueObject {
  int instance = 0;
  std::string id;
  int class_id = 0;
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  std::vector<ObjectPort> ports;
};
struct TruePipe {
  int object_a = -1;  ///< index into the objects
  std::string port_a;
  int object_b = -1;  ///< -1: a free end
  std::string port_b;
};
struct TrueStructure {
  std::vector<TrueObject> objects;
  std::vector<TruePipe> pipes;
};

struct TwinScoreConfig {
  double match_m = 0.05;       ///< an object is found when the right class stands this close, m
  double align_gate_m = 0.25;  ///< objects this close (any class) fix the map-to-world alignment
  int min_observations = 5;    ///< pose errors are reported for objects seen this often
};

struct ObjectPoseError {
  int twin = -1, truth = -1;  ///< indices
  int class_id = 0, observations = 0;
  double position_m = 0, angle_rad = 0;              ///< the written (squared) pose, aligned
  double fused_position_m = 0, fused_angle_rad = 0;  ///< the fused pose before squaring
  double unaligned_position_m = 0;                   ///< map frame placed by the first scan only
};

struct ClassPoseErrors {
  int class_id = 0, objects = 0;  ///< found objects with min_observations or more
  double median_position_m = 0, median_angle_rad = 0;
};

struct TwinScores {
  int true_objects = 0, twin_objects = 0, found = 0;
  double precision = 0, recall = 0, f1 = 0;
  /// The rigid transform (Umeyama, no scale) that lays the map on the world, from the objects
  /// near each other: the map frame is the first scan's navigation frame, not the world's.
  Eigen::Isometry3d T_world_map = Eigen::Isometry3d::Identity();
  std::vector<ObjectPoseError> objects;  ///< the found ones
  std::vector<ClassPoseErrors> by_class;
  ClassPoseErrors all;  ///< every class together (class_id 0)
  double median_fused_position_m = 0, median_fused_angle_rad = 0, median_unaligned_position_m = 0;
  int true_connections = 0, twin_connections = 0, connections_right = 0;
  double connection_precision = 0, connection_recall = 0, connection_f1 = 0;
};

/// Scores the twin against the true structure. `T_world_map_guess`: the first
/// scan's true pose times its navigation pose's inverse (the start of the alignment).
TwinScores scoreTwin(const StructureTwin& twin, const std::vector<ObjectClass>& classes,
                     const std::vector<ModelCloud>& models, const TrueStructure& truth,
                     const Eigen::Isometry3d& T_world_map_guess,
                     const TwinScoreConfig& config = {});

}  // namespace pipescan::recognition
