#include "pipescan/recognition/tracking/ObjectTracking.hpp"

#include <map>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/NameTable.hpp"

namespace pipescan::recognition {

namespace {

constexpr core::Named<Association> kAssociationNames[] = {{Association::kIjcbb, "ijcbb"},
                                                          {Association::kIcnn, "icnn"},
                                                          {Association::kTruth, "truth"},
                                                          {Association::kSlam, "slam"}};

}  // namespace

const char* associationName(Association a) {
  return core::nameOf(kAssociationNames, a);
}

std::optional<Association> parseAssociation(const std::string& name) {
  return core::valueNamed(kAssociationNames, name);
}

namespace {

void join(Track& track, int scan, int object, const Eigen::Vector3d& position_map) {
  const double n = static_cast<double>(track.observations.size());
  track.position_map = (track.position_map * n + position_map) / (n + 1.0);
  track.observations.emplace_back(scan, object);
}

}  // namespace

TrackingResult trackObjects(const std::vector<ScanObjects>& scans, Association method,
                            const TrackingConfig& config) {
  TrackingResult r;
  r.method = method;
  r.track_of.resize(scans.size());
  std::map<int, int> track_of_instance;  // kTruth
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const ScanObjects& s = scans[k];
    // Where the scan goes: navigation's pose (ICNN, truth), or for IJCBB the previous
    // estimate moved by navigation's increment, corrected below.
    Eigen::Isometry3d T = s.T_world_scanner_nav;
    if (method == Association::kIjcbb && k > 0)
      T = r.T_map_scanner[k - 1] * scans[k - 1].T_world_scanner_nav.inverse() *
          s.T_world_scanner_nav;
    std::vector<Eigen::Vector3d> features;
    for (const Track& t : r.tracks) features.push_back(t.position_map);
    std::vector<int> pairing(s.positions.size(), -1);
    if (method == Association::kIjcbb) {
      IjcbbResult a = ijcbb(s.positions, features, T, config.ijcbb);
      if (k > 0) T = a.T_features_measurements;
      pairing = a.pairing;
      rejoinUnpaired(s.positions, features, T, config.rejoin_gate_m, pairing);
      r.ijcbb.push_back(std::move(a));
    } else if (method == Association::kIcnn) {
      pairing = icnn(s.positions, features, T, config.icnn_gate_m);
    } else {
      PIPESCAN_CHECK(method == Association::kTruth);  // kSlam: runObjectSlam
      PIPESCAN_CHECK_EQ(s.instances.size(), s.positions.size());
      for (std::size_t i = 0; i < s.positions.size(); ++i) {
        const auto it = track_of_instance.find(s.instances[i]);
        if (s.instances[i] >= 0 && it != track_of_instance.end()) pairing[i] = it->second;
      }
    }
    r.T_map_scanner.push_back(T);
    r.track_of[k].assign(s.positions.size(), -1);
    for (std::size_t i = 0; i < s.positions.size(); ++i) {
      int t = pairing[i];
      if (t < 0) {
        t = static_cast<int>(r.tracks.size());
        r.tracks.emplace_back();
        if (method == Association::kTruth && s.instances[i] >= 0)
          track_of_instance[s.instances[i]] = t;
      }
      join(r.tracks[t], static_cast<int>(k), static_cast<int>(i), T * s.positions[i]);
      r.track_of[k][i] = t;
    }
  }
  return r;
}

}  // namespace pipescan::recognition
