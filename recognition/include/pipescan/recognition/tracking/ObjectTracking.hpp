#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/recognition/tracking/Ijcbb.hpp"

namespace pipescan::recognition {

/// How observations of one scan are associated with the map's tracks.
enum class Association {
  kIjcbb,  ///< §3.1: inter-object distances, scans placed by the chained transforms
  kIcnn,   ///< nearest neighbour, scans placed by dead-reckoning navigation
  kTruth,  ///< the simulator's instance labels (the oracle the others are scored against)
  kSlam,   ///< §7: IJCBB against the map a pose graph predicts, scans placed by the graph
};
const char* associationName(Association a);
std::optional<Association> parseAssociation(const std::string& name);

/// One scan's object locations, as the scan pipeline found them.
struct ScanObjects {
  /// Navigation's scanner pose (dead reckoning, the sidecar's assumed pose).
  Eigen::Isometry3d T_world_scanner_nav = Eigen::Isometry3d::Identity();
  double t_s = 0;         ///< the scan's start on the mission's clock, s
  double dvl_lost_s = 0;  ///< time without DVL bottom lock since the previous scan's start, s
  std::vector<Eigen::Vector3d> positions;  ///< scanner frame, m
  /// For kTruth only: the true instance of each object, -1 for a false detection.
  std::vector<int> instances;
};

struct TrackingConfig {
  IjcbbConfig ijcbb;
  double icnn_gate_m = 0.25;  ///< ICNN pairs within this distance, m (objects are >= 0.3 m apart)
  /// After IJCBB has placed a scan, an observation it left unpaired joins the nearest unpaired
  /// track within this distance, m, before it may start a track of its own: an object whose
  /// location erred by more than Eq. 2's tolerance in one scan would otherwise be mapped twice.
  double rejoin_gate_m = 0.15;
};

/// An object of the map: where it is and which observations are it.
struct Track {
  Eigen::Vector3d position_map = Eigen::Vector3d::Zero();  ///< mean of its observations, m
  std::vector<std::pair<int, int>> observations;           ///< (scan, object) in order
};

struct TrackingResult {
  Association method = Association::kIjcbb;
  std::vector<Track> tracks;                     ///< ids: indices
  std::vector<std::vector<int>> track_of;        ///< [scan][object]: its track
  std::vector<Eigen::Isometry3d> T_map_scanner;  ///< each scan as the method placed it
  std::vector<IjcbbResult> ijcbb;  ///< kIjcbb: per scan (the first has nothing to pair with)
};

/// Builds the object map scan after scan: each scan is associated against every track of the
/// map (an object out of view for some scans is found again), paired observations join their
/// track, the others start tracks. The map frame is the first scan's navigation frame. IJCBB
/// predicts each scan's pose by the navigation's increment from the previous scan's estimate
/// and corrects it by the transform of the pairing.
TrackingResult trackObjects(const std::vector<ScanObjects>& scans, Association method,
                            const TrackingConfig& config = {});

}  // namespace pipescan::recognition
