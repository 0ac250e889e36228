#include "pipescan/recognition/slam/ObjectSlam.hpp"

#include <algorithm>
#include <cmath>

namespace pipescan::recognition {

namespace {

// The SLAM's state between scans: the graph, which factor holds which observation, and the
// odometry's variance since the map last placed a scan.
struct SlamState {
  explicit SlamState(const SlamConfig& c) : config(c), graph(c.graph) {
    if (c.estimate_velocity_bias) graph.addVelocityBias(std::max(c.navigation.dvl_bias_mps, 1e-4));
  }
  const SlamConfig& config;
  PoseGraph graph;
  std::vector<std::vector<int>> object_of;  // [scan][observation]: its object node
  std::vector<std::vector<int>> factor_of;  // [scan][observation]: its factor
  double unplaced_variance_m2 = 0, unplaced_s = 0;
  int pairings_undone = 0, iterations = 0;

  double sigma(const Eigen::Vector3d& p) const {
    return config.observation_sigma_m + config.observation_sigma_per_m * p.norm();
  }
  void observe(int k, int i, int object, const Eigen::Vector3d& p) {
    object_of[k][i] = object;
    factor_of[k][i] = graph.addObservation(k, object, p, sigma(p));
  }
  void solve(int k, bool final) {
    const int first_free = config.window_scans > 0 ? k + 1 - config.window_scans : 0;
    iterations += graph.solve(final ? 0 : std::max(first_free, 0), final).iterations;
  }
};

// Where scan k goes before its objects are seen: the previous estimate moved by navigation's
// increment (Algorithm 1's prediction), the odometry factor that carries it, and the gate that
// the odometry's variance since the last placed scan allows.
struct Prediction {
  Eigen::Isometry3d T_map_scanner = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_prev_scan = Eigen::Isometry3d::Identity();
  MotionSigmas motion;
  double dt_s = 0;
  double gate_m = 0;
};

Prediction predict(const std::vector<ScanObjects>& scans, std::size_t k, SlamState& s) {
  const ScanObjects& scan = scans[k];
  Prediction p;
  if (k == 0) {
    p.T_map_scanner = scan.T_world_scanner_nav;
    p.gate_m = s.config.min_gate_m;
    return p;
  }
  const ScanObjects& prev = scans[k - 1];
  p.T_prev_scan = prev.T_world_scanner_nav.inverse() * scan.T_world_scanner_nav;
  const double dt = scan.t_s - prev.t_s;
  // The gate allows for the bias whether or not the graph has measured it yet.
  const MotionSigmas with_bias = motionSigmas(s.config.navigation, dt, scan.dvl_lost_s);
  p.motion =
      motionSigmas(s.config.navigation, dt, scan.dvl_lost_s, s.config.estimate_velocity_bias);
  p.dt_s = dt;
  s.unplaced_variance_m2 += with_bias.translation_m * with_bias.translation_m;
  s.unplaced_s += scan.t_s - prev.t_s;
  const double o = s.config.observation_sigma_m;
  p.gate_m = std::clamp(s.config.gate_sigmas * std::sqrt(s.unplaced_variance_m2 + 2 * o * o) +
                            jumpBound(s.config.navigation, s.unplaced_s),
                        s.config.min_gate_m, s.config.max_gate_m);
  p.T_map_scanner = s.graph.scanPose(static_cast<int>(k - 1)) * p.T_prev_scan;
  return p;
}

// Pairings of scan k that the solved graph does not fit are undone: each such observation
// becomes an object of its own. Returns how many.
int undoRejected(std::size_t k, const ScanObjects& scan, SlamState& s) {
  int undone = 0;
  for (std::size_t i = 0; i < scan.positions.size(); ++i) {
    const int f = s.factor_of[k][i];
    if (s.graph.observationChi2(f) <= s.config.reject_chi2) continue;
    s.graph.removeObservation(f);
    const Eigen::Vector3d p = s.graph.scanPose(static_cast<int>(k)) * scan.positions[i];
    s.observe(static_cast<int>(k), static_cast<int>(i), s.graph.addObject(p), scan.positions[i]);
    ++undone;
  }
  return undone;
}

// The graph's objects as tracks (those that kept an observation), scans as it placed them.
TrackingResult tracksOf(const SlamState& s, std::size_t scans) {
  TrackingResult r;
  r.method = Association::kSlam;
  std::vector<int> track_of_object(s.graph.objects(), -1);
  r.track_of.resize(scans);
  for (std::size_t k = 0; k < scans; ++k) {
    r.T_map_scanner.push_back(s.graph.scanPose(static_cast<int>(k)));
    for (std::size_t i = 0; i < s.object_of[k].size(); ++i) {
      int& t = track_of_object[s.object_of[k][i]];
      if (t < 0) {
        t = static_cast<int>(r.tracks.size());
        r.tracks.emplace_back();
        r.tracks.back().position_map = s.graph.objectPosition(s.object_of[k][i]);
      }
      r.tracks[t].observations.emplace_back(static_cast<int>(k), static_cast<int>(i));
      r.track_of[k].push_back(t);
    }
  }
  return r;
}

}  // namespace

SlamResult runObjectSlam(const std::vector<ScanObjects>& scans, const SlamConfig& config) {
  SlamState s(config);
  std::vector<IjcbbResult> associations;  // per scan
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const ScanObjects& scan = scans[k];
    const Prediction prediction = predict(scans, k, s);
    Eigen::Isometry3d T = prediction.T_map_scanner;
    std::vector<Eigen::Vector3d> features;
    for (int j = 0; j < s.graph.objects(); ++j) features.push_back(s.graph.objectPosition(j));
    IjcbbConfig ij = config.ijcbb;
    ij.max_offset_m = prediction.gate_m;
    IjcbbResult a = ijcbb(scan.positions, features, T, ij);
    if (k > 0 && a.pairs > 0) T = a.T_features_measurements;
    std::vector<int> pairing = a.pairing;
    rejoinUnpaired(scan.positions, features, T, config.rejoin_gate_m, pairing);
    associations.push_back(std::move(a));

    s.graph.addScan(T);
    if (k > 0)
      s.graph.addMotion(static_cast<int>(k - 1), static_cast<int>(k), prediction.T_prev_scan,
                        prediction.motion, prediction.dt_s);
    s.graph.addPrior(static_cast<int>(k),
                     absolutePrior(config.navigation, scan.T_world_scanner_nav));
    s.object_of.emplace_back(scan.positions.size(), -1);
    s.factor_of.emplace_back(scan.positions.size(), -1);
    bool placed = false;
    for (std::size_t i = 0; i < scan.positions.size(); ++i) {
      const int object = pairing[i] >= 0 ? pairing[i] : s.graph.addObject(T * scan.positions[i]);
      placed |= pairing[i] >= 0;
      s.observe(static_cast<int>(k), static_cast<int>(i), object, scan.positions[i]);
    }
    if (k == 0) continue;
    s.solve(static_cast<int>(k), false);
    if (const int undone = undoRejected(k, scan, s); undone > 0) {
      s.pairings_undone += undone;
      s.solve(static_cast<int>(k), false);
    }
    if (placed) s.unplaced_variance_m2 = s.unplaced_s = 0;
  }
  if (scans.size() > 1) s.solve(static_cast<int>(scans.size()), true);
  SlamResult out;
  out.tracking = tracksOf(s, scans.size());
  out.tracking.ijcbb = std::move(associations);
  out.position_sigma_m = s.graph.positionSigmas();
  out.pairings_undone = s.pairings_undone;
  out.solver_iterations = s.iterations;
  out.velocity_bias_mps = s.graph.velocityBias();
  return out;
}

}  // namespace pipescan::recognition
