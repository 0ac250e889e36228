#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "pipescan/recognition/database/ViewDatabase.hpp"
#include "pipescan/recognition/pose/ModelCloud.hpp"
#include "pipescan/recognition/pose/TrackPose.hpp"

namespace pipescan::recognition {

/// The structure rebuilt from a mission: recognised objects with class and pose,
/// the detected pipes joined to the ports they enter.
struct TwinConfig {
  /// A track seen fewer times, or whose poses agree fewer times, is not written: on the
  /// default mission the 13 objects had 41 to 99 observations and 16 to 70 agreeing poses, the
  /// 14 tracks of false detections (an object's second candidate, a pipe's end) 3 to 16 and 1
  /// to 3.
  int min_observations = 5;
  int min_poses = 4;
  /// Of two objects nearer than this, the one seen more is kept, m: objects' origins stand
  /// further apart (the shortest pipe between two of the smallest ports: 0.27 m).
  double min_separation_m = 0.2;
  int min_connection_scans = 2;  ///< scans in which one pipe must enter both objects
  double port_angle_rad = 0.45;  ///< a port takes a pipe within this of its axis, rad
  /// Structures are built square: an object within this of the structure's axes (rad) is
  /// turned onto them, and the pipes between such objects are made exactly collinear.
  double snap_angle_rad = 0.21;
  double loop_tolerance_m = 0.002;  ///< a pipe that would close a loop this far off is dropped
  double min_pipe_m = 0.01;         ///< shorter (or negative) pipes are dropped, m
  /// A pipe seen entering two objects leaves no room between them: an object without pipes of
  /// its own whose origin lies this close to one (the pipe's radius and the smallest object's
  /// half size) is a false detection (a leg under the pipe, say), m.
  double pipe_clearance_m = 0.07;
  TrackPoseConfig pose;
};

/// What the closed loop knows of one track.
struct TwinTrack {
  int class_id = 0;      ///< the estimated class (0: none)
  int observations = 0;  ///< observations in the track
  Eigen::Vector3d position_map = Eigen::Vector3d::Zero();
  std::vector<MapPose> poses;  ///< its observations' poses for that class, map frame
};

/// One pipe of one scan entering the objects of two tracks.
struct PipeSighting {
  int track_a = -1, track_b = -1;
};

struct TwinObject {
  std::string id;  ///< "t<track>"
  int track = -1;
  int class_id = 0;
  std::string slug;
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();  ///< as written (map frame)
  FusedPose fused;  ///< the track's fused pose, before it was squared
  int observations = 0;
  bool squared = false;  ///< turned onto the structure's axes
};

struct TwinPipe {
  int a = -1, b = -1;  ///< indices into the objects
  std::string port_a, port_b;
  int scans = 0;  ///< sightings of it
};

struct StructureTwin {
  std::vector<TwinObject> objects;
  std::vector<TwinPipe> pipes;
  Eigen::Matrix3d R_map_structure = Eigen::Matrix3d::Identity();  ///< the structure's axes
  int tracks_without_pose = 0;  ///< tracks seen enough but never posed
  int tracks_too_close = 0;     ///< dropped for another object within min_separation_m
  int tracks_on_pipes = 0;      ///< dropped for standing on a pipe between two others
  int connections_dropped = 0;  ///< pipe sightings that could not become a pipe
};

/// Builds the twin from the tracks (indices: track ids), the pipe sightings and the
/// database's classes (slug, ports) with their models' symmetries.
StructureTwin buildTwin(const std::vector<TwinTrack>& tracks,
                        const std::vector<PipeSighting>& sightings,
                        const std::vector<ObjectClass>& classes,
                        const std::vector<ModelCloud>& models, const TwinConfig& config = {});

/// Where the structure stands (the rebuilt scene needs a tank).
struct TwinEnvironment {
  std::string name = "twin";
  Eigen::Vector3d tank_size_m{16.0, 8.0, 5.0};
  bool walls = true;
  double refractive_index = 1.333;
  double attenuation_per_m = 0.2;
};

/// The twin as a scene YAML (scenes/README.md's format) that `pipescan scene check` accepts.
/// Throws core::InputError for a twin it cannot write: a non-finite pose, an object without
/// a model slug, two objects with one id, a pipe naming a missing object or port, a port
/// used twice.
std::string twinSceneYaml(const StructureTwin& twin, const std::vector<ObjectClass>& classes,
                          const TwinEnvironment& environment = {});

}  // namespace pipescan::recognition
