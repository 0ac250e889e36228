#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "pipescan/core/Progress.hpp"
#include "pipescan/sim/mission/Navigation.hpp"
#include "pipescan/sim/mission/Trajectory.hpp"
#include "pipescan/sim/scanner/Scanner.hpp"
#include "pipescan/sim/scanner/ScannerProfile.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::sim {

/// A mission as its file describes it (format: scenes/README.md, "Missions").
struct MissionSpec {
  std::string name;
  std::filesystem::path file;  ///< where it was read from (names it in errors and the manifest)
  std::string text;            ///< the file's bytes (part of the resume key)
  Eigen::Isometry3d T_body_scanner = Eigen::Isometry3d::Identity();  ///< the scanner's mount
  std::vector<Waypoint> waypoints;  ///< the commanded trajectory; scans start at flagged ones
  StationKeeping station_keeping;
  NavigationConfig navigation;

  /// Start times of the scans, in order.
  std::vector<double> scanTimes() const;
};

/// The default mount: `position` in the body frame (x forward, y left, z up), the optical
/// axis pointing forward and `tilt_down_rad` below the horizontal, image rows downward.
Eigen::Isometry3d forwardLookingMount(const Eigen::Vector3d& position_m, double tilt_down_rad,
                                      double pan_left_rad = 0.0);

/// Reads a mission YAML; throws core::InputError with file, line and reason.
MissionSpec loadMission(const std::filesystem::path& file);
MissionSpec parseMission(const std::string& yaml_text, const std::filesystem::path& file);

struct MissionConfig {
  Deskew deskew = Deskew::kNone;  ///< kPose assembles each scan with the navigation estimate
  double noise_scale = 1.0;       ///< multiplies every scanner noise source (not navigation's)
  ReconstructionModel reconstruction = ReconstructionModel::kExact;
  std::uint64_t seed = 1;            ///< the scans, the residual motion and the navigation
  int max_scans = -1;                ///< simulate only the first N scans; -1: all
  std::string profile_file;          ///< for the manifest; empty: the built-in profile
  std::filesystem::path models_dir;  ///< for the manifest
};

struct MissionSummary {
  int scans = 0;                ///< scans in the output folder
  int resumed = 0;              ///< of which were found complete from an earlier run
  std::size_t points = 0;       ///< over all scans
  std::size_t cloud_bytes = 0;  ///< PCD bytes over all scans
  std::size_t jumps = 0;        ///< navigation jumps
};

/// The true vehicle motion of a mission (commanded trajectory plus station-keeping residual).
VehicleTrajectory missionTrajectory(const MissionSpec& mission, std::uint64_t seed);

/// Runs the mission: navigation, then one scan per station, writing into `out_dir`
/// `scans/scan-NNNN.pcd` with sidecars, `navigation.csv`, the pictures and `manifest.json`.
/// Every file is written atomically; a rerun with the same inputs skips complete scans, so a
/// killed run resumed ends with the bytes of an uninterrupted one. Throws core::InputError
/// when the trajectory leaves the water or runs into the structure, or when `out_dir` holds
/// another mission's output.
MissionSummary runMission(const Scene& scene, const MissionSpec& mission,
                          const ScannerProfile& profile, const std::filesystem::path& out_dir,
                          const MissionConfig& config = {},
                          core::Progress& progress = core::Progress::silent());

}  // namespace pipescan::sim
