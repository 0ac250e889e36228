#include <yaml-cpp/yaml.h>

#include <cmath>

#include "YamlReader.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/sim/mission/Mission.hpp"

namespace pipescan::sim {
namespace {

// Bounds on a mission: 100 times the paper's experiment in scans, a day at 10 Hz of
// navigation (~60 MB of navigation.csv), a 10 km box around the structure.
constexpr int kMaxStations = 10000;
constexpr double kMaxNavigationSamples = 1e6;
constexpr double kMaxDistanceM = 1e4;
// Station times: at least a millisecond (as between listed waypoints: closer ones ask for
// speeds beyond any vehicle, and below about 1e-16 of the clock two waypoints share a time),
// at most a day a station, and every time within 1e7 s (four months) of zero, where a double
// still resolves 2e-9 s.
constexpr double kMinStepS = 1e-3;
constexpr double kMaxStationS = 86400.0;
constexpr double kMaxTimeS = 1e7;

constexpr double kDeg = M_PI / 180.0;

class MissionParser {
 public:
  explicit MissionParser(const std::filesystem::path& file) : r_(file.string()) {}

  MissionSpec parse(const std::string& text) {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw core::InputError(e.msg, r_.file(), e.mark.line + 1);
    }
    if (!root.IsMap()) throw core::InputError("a mission must be a YAML mapping", r_.file(), 1);
    r_.allowKeys(root, {"name", "mount", "trajectory", "station_keeping", "navigation"},
                 "the mission");
    MissionSpec m;
    m.text = text;
    m.name = root["name"] ? r_.text(root["name"], "name") : std::string("mission");
    m.T_body_scanner = mount(root["mount"]);
    if (!root["trajectory"]) r_.fail(root, "the mission has no 'trajectory'");
    m.waypoints = trajectory(root["trajectory"]);
    if (root["station_keeping"]) m.station_keeping = stationKeeping(root["station_keeping"]);
    if (root["navigation"]) m.navigation = navigation(root["navigation"]);
    return m;
  }

 private:
  double number(const YAML::Node& map, const char* key, double fallback) const {
    return map[key] ? r_.number(map[key], key) : fallback;
  }
  double positive(const YAML::Node& map, const char* key, double fallback) const {
    return map[key] ? r_.positive(map[key], key) : fallback;
  }
  double nonNegative(const YAML::Node& map, const char* key, double fallback) const {
    if (!map[key]) return fallback;
    const double v = r_.number(map[key], key);
    if (v < 0) r_.fail(map[key], core::str(key, " must not be negative (got ", v, ")"));
    return v;
  }
  // A non-negative number of at most `max` (with its unit in the message).
  double bounded(const YAML::Node& map, const char* key, double fallback, double max,
                 const char* unit) const {
    const double v = nonNegative(map, key, fallback);
    if (map[key] && v > max)
      r_.fail(map[key], core::str(key, " must be at most ", max, " ", unit, " (got ", v, ")"));
    return v;
  }
  // A hold, transit or start time in seconds, `min` to `max`.
  double seconds(const YAML::Node& map, const char* key, double fallback, double min,
                 double max) const {
    if (!map[key]) return fallback;
    const double v = r_.number(map[key], key);
    if (!(v >= min && v <= max))
      r_.fail(map[key], core::str(key, " must be ", min, " to ", max, " s (got ", v, ")"));
    return v;
  }
  int count(const YAML::Node& map, const char* key, int fallback) const {
    if (!map[key]) return fallback;
    const double v = r_.number(map[key], key);
    if (v < 1 || v != std::floor(v) || v > kMaxStations)
      r_.fail(map[key],
              core::str(key, " must be a whole number 1 to ", kMaxStations, " (got ", v, ")"));
    return static_cast<int>(v);
  }
  // A number, or a pair [a, b] (start and end, or semi-axes).
  Eigen::Vector2d pair(const YAML::Node& map, const char* key, double fallback) const {
    if (!map[key]) return {fallback, fallback};
    if (map[key].IsSequence()) return r_.vector(map[key], 2, key);
    const double v = r_.number(map[key], key);
    return {v, v};
  }

  Eigen::Isometry3d mount(const YAML::Node& n) const {
    if (!n) return forwardLookingMount(Eigen::Vector3d(0.6, 0.0, -0.3), 25 * kDeg);
    r_.allowKeys(n, {"position", "tilt_down_deg", "pan_left_deg"}, "mount");
    const Eigen::Vector3d p = n["position"]
                                  ? Eigen::Vector3d(r_.vector(n["position"], 3, "position"))
                                  : Eigen::Vector3d::Zero();
    const double tilt = number(n, "tilt_down_deg", 25.0);
    if (std::abs(tilt) > 90) r_.fail(n["tilt_down_deg"], "tilt_down_deg must be within +-90");
    return forwardLookingMount(p, tilt * kDeg, number(n, "pan_left_deg", 0.0) * kDeg);
  }

  std::vector<Waypoint> trajectory(const YAML::Node& n) const {
    r_.allowKeys(n, {"orbit", "lawnmower", "waypoints"}, "trajectory");
    if (n.size() != 1) r_.fail(n, "trajectory needs exactly one of orbit, lawnmower, waypoints");
    if (n["orbit"]) return orbit(n["orbit"]);
    if (n["lawnmower"]) return lawnmower(n["lawnmower"]);
    return waypointList(n["waypoints"]);
  }

  std::vector<Waypoint> orbit(const YAML::Node& n) const {
    r_.allowKeys(n,
                 {"center", "radius", "height", "stations", "laps", "start_angle_deg", "hold_s",
                  "transit_s", "start_s"},
                 "orbit");
    OrbitConfig c;
    if (n["center"]) c.center_m = r_.vector(n["center"], 2, "center");
    const Eigen::Vector2d radius = pair(n, "radius", 3.0);
    if (!(radius.minCoeff() > 0)) r_.fail(n["radius"], "radius must be positive");
    c.radius_x_m = radius.x();
    c.radius_y_m = radius.y();
    const Eigen::Vector2d height = pair(n, "height", 2.0);
    c.height_start_m = height.x();
    c.height_end_m = height.y();
    c.stations = count(n, "stations", c.stations);
    c.laps = positive(n, "laps", c.laps);
    c.start_angle_rad = number(n, "start_angle_deg", c.start_angle_rad / kDeg) * kDeg;
    c.hold_s = seconds(n, "hold_s", c.hold_s, kMinStepS, kMaxStationS);
    c.transit_s = seconds(n, "transit_s", c.transit_s, kMinStepS, kMaxStationS);
    c.start_s = seconds(n, "start_s", c.start_s, 0.0, kMaxTimeS);
    return orbitWaypoints(c);
  }

  std::vector<Waypoint> lawnmower(const YAML::Node& n) const {
    r_.allowKeys(n,
                 {"center", "size", "heading_deg", "height", "rows", "stations_per_row", "hold_s",
                  "transit_s", "start_s"},
                 "lawnmower");
    LawnmowerConfig c;
    if (n["center"]) c.center_m = r_.vector(n["center"], 2, "center");
    if (n["size"]) {
      c.size_m = r_.vector(n["size"], 2, "size");
      if (c.size_m.minCoeff() < 0) r_.fail(n["size"], "size must not be negative");
    }
    c.heading_rad = number(n, "heading_deg", 0.0) * kDeg;
    c.height_m = number(n, "height", c.height_m);
    c.rows = count(n, "rows", c.rows);
    c.stations_per_row = count(n, "stations_per_row", c.stations_per_row);
    c.hold_s = seconds(n, "hold_s", c.hold_s, kMinStepS, kMaxStationS);
    c.transit_s = seconds(n, "transit_s", c.transit_s, kMinStepS, kMaxStationS);
    c.start_s = seconds(n, "start_s", c.start_s, 0.0, kMaxTimeS);
    return lawnmowerWaypoints(c);
  }

  std::vector<Waypoint> waypointList(const YAML::Node& n) const {
    if (!n.IsSequence() || n.size() == 0) r_.fail(n, "waypoints must be a non-empty list");
    std::vector<Waypoint> out;
    for (const auto& w : n) {
      r_.allowKeys(w, {"t", "position", "rpy_deg", "scan"}, "a waypoint");
      if (!w["t"] || !w["position"]) r_.fail(w, "a waypoint needs t and position");
      Waypoint p;
      p.t_s = r_.number(w["t"], "t");
      if (std::abs(p.t_s) > kMaxTimeS)
        r_.fail(w["t"], core::str("t must be within +-", kMaxTimeS, " s (got ", p.t_s, ")"));
      // At least 1 ms apart: closer waypoints ask for speeds beyond any vehicle (1e-320 s
      // apart once gave infinite velocities and NaN poses).
      if (!out.empty() && !(p.t_s >= out.back().t_s + 1e-3))
        r_.fail(w["t"], core::str("waypoint times must increase by at least 0.001 s (", p.t_s,
                                  " after ", out.back().t_s, ")"));
      p.position_m = r_.vector(w["position"], 3, "position");
      const Eigen::Vector3d rpy = w["rpy_deg"]
                                      ? Eigen::Vector3d(r_.vector(w["rpy_deg"], 3, "rpy_deg"))
                                      : Eigen::Vector3d::Zero();
      p.orientation = orientationFromRpy(rpy.x() * kDeg, rpy.y() * kDeg, rpy.z() * kDeg);
      if (w["scan"]) {
        try {
          p.scan = w["scan"].as<bool>();
        } catch (const YAML::Exception&) {
          r_.fail(w["scan"], "scan must be true or false");
        }
      }
      out.push_back(p);
    }
    return out;
  }

  Oscillation oscillation(const YAML::Node& n, const char* what, const char* amplitude_key,
                          double amplitude_unit, Oscillation fallback) const {
    if (!n) return fallback;
    r_.allowKeys(n, {amplitude_key, "frequency_hz"}, what);
    Oscillation o;
    o.amplitude =
        nonNegative(n, amplitude_key, fallback.amplitude / amplitude_unit) * amplitude_unit;
    o.frequency_hz = nonNegative(n, "frequency_hz", fallback.frequency_hz);
    return o;
  }

  StationKeeping stationKeeping(const YAML::Node& n) const {
    r_.allowKeys(n, {"surge", "sway", "heave", "yaw"}, "station_keeping");
    StationKeeping s;
    s.surge = oscillation(n["surge"], "surge", "amplitude_m", 1.0, s.surge);
    s.sway = oscillation(n["sway"], "sway", "amplitude_m", 1.0, s.sway);
    s.heave = oscillation(n["heave"], "heave", "amplitude_m", 1.0, s.heave);
    s.yaw = oscillation(n["yaw"], "yaw", "amplitude_deg", kDeg, s.yaw);
    return s;
  }

  NavigationConfig navigation(const YAML::Node& n) const {
    r_.allowKeys(n,
                 {"rate_hz", "dvl_noise_mps", "dvl_bias_mps", "dvl_dropout_rate_per_s",
                  "dvl_dropout_mean_s", "heading_noise_deg", "attitude_noise_deg", "depth_noise_m",
                  "jump_rate_per_s", "jump_rate_near_wall_per_s", "near_wall_m", "jump_sigma_m",
                  "forced_jumps", "forced_dropouts"},
                 "navigation");
    NavigationConfig c;
    c.rate_hz = positive(n, "rate_hz", c.rate_hz);
    if (c.rate_hz > 1000) r_.fail(n["rate_hz"], "rate_hz must be at most 1000");
    c.dvl_noise_mps = bounded(n, "dvl_noise_mps", c.dvl_noise_mps, 10.0, "m/s");
    if (n["dvl_bias_mps"]) {
      c.dvl_bias_mps = r_.vector(n["dvl_bias_mps"], 3, "dvl_bias_mps");
      if (c.dvl_bias_mps.cwiseAbs().maxCoeff() > 10.0)
        r_.fail(n["dvl_bias_mps"], "dvl_bias_mps must be within +-10 m/s");
    }
    c.dvl_dropout_rate_per_s =
        bounded(n, "dvl_dropout_rate_per_s", c.dvl_dropout_rate_per_s, 100.0, "per s");
    c.dvl_dropout_mean_s = bounded(n, "dvl_dropout_mean_s", c.dvl_dropout_mean_s, 1e5, "s");
    c.heading_noise_rad =
        bounded(n, "heading_noise_deg", c.heading_noise_rad / kDeg, 180.0, "deg") * kDeg;
    c.attitude_noise_rad =
        bounded(n, "attitude_noise_deg", c.attitude_noise_rad / kDeg, 180.0, "deg") * kDeg;
    c.depth_noise_m = bounded(n, "depth_noise_m", c.depth_noise_m, 100.0, "m");
    c.jump_rate_per_s = bounded(n, "jump_rate_per_s", c.jump_rate_per_s, 100.0, "per s");
    c.jump_rate_near_wall_per_s =
        bounded(n, "jump_rate_near_wall_per_s", c.jump_rate_near_wall_per_s, 100.0, "per s");
    c.near_wall_m = bounded(n, "near_wall_m", c.near_wall_m, 1e4, "m");
    c.jump_sigma_m = bounded(n, "jump_sigma_m", c.jump_sigma_m, 100.0, "m");
    if (const auto& list = n["forced_jumps"]) {
      if (!list.IsSequence()) r_.fail(list, "forced_jumps must be a list");
      for (const auto& j : list) {
        r_.allowKeys(j, {"t", "offset"}, "a forced jump");
        if (!j["t"] || !j["offset"]) r_.fail(j, "a forced jump needs t and offset");
        const Eigen::Vector3d offset = r_.vector(j["offset"], 3, "offset");
        if (offset.cwiseAbs().maxCoeff() > 100.0)
          r_.fail(j["offset"], "offset must be within +-100 m");
        c.forced_jumps.push_back({r_.number(j["t"], "t"), offset});
      }
    }
    if (const auto& list = n["forced_dropouts"]) {
      if (!list.IsSequence()) r_.fail(list, "forced_dropouts must be a list");
      for (const auto& d : list) {
        r_.allowKeys(d, {"t", "duration_s"}, "a forced dropout");
        if (!d["t"] || !d["duration_s"]) r_.fail(d, "a forced dropout needs t and duration_s");
        const double t = r_.number(d["t"], "t");
        const double length = r_.number(d["duration_s"], "duration_s");
        if (std::abs(t) > kMaxTimeS)
          r_.fail(d["t"], core::str("t must be within +-", kMaxTimeS, " s"));
        if (!(length > 0 && length <= kMaxTimeS))
          r_.fail(d["duration_s"], core::str("duration_s must be above 0 and at most ", kMaxTimeS,
                                             " s (got ", length, ")"));
        c.forced_dropouts.emplace_back(t, t + length);
      }
    }
    return c;
  }

  Reader r_;
};

}  // namespace

std::vector<double> MissionSpec::scanTimes() const {
  std::vector<double> t;
  for (const auto& w : waypoints)
    if (w.scan) t.push_back(w.t_s);
  return t;
}

Eigen::Isometry3d forwardLookingMount(const Eigen::Vector3d& position_m, double tilt_down_rad,
                                      double pan_left_rad) {
  // Scanner axes in the body frame: z forward and down, y (rows) down, x (columns) right.
  const double c = std::cos(tilt_down_rad), s = std::sin(tilt_down_rad);
  Eigen::Matrix3d R;
  R.col(2) = Eigen::Vector3d(c, 0, -s);
  R.col(1) = Eigen::Vector3d(-s, 0, -c);
  R.col(0) = R.col(1).cross(R.col(2));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(pan_left_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
  T.translation() = position_m;
  return T;
}

MissionSpec parseMission(const std::string& yaml_text, const std::filesystem::path& file) {
  MissionSpec m =
      translateYamlErrors(file.string(), [&] { return MissionParser(file).parse(yaml_text); });
  m.file = file;
  if (m.scanTimes().empty())
    throw core::InputError("the trajectory has no scan (no waypoint with scan: true)",
                           file.string());
  // Bounds on what the mission asks for as a whole: scans, navigation samples (kept in memory
  // and written to navigation.csv) and where the vehicle goes (a pose reaches Embree).
  const std::size_t scans = m.scanTimes().size();
  if (scans > static_cast<std::size_t>(kMaxStations))
    throw core::InputError(
        core::str("the trajectory has ", scans, " scans, more than ", kMaxStations), file.string());
  const double duration_s = m.waypoints.back().t_s - m.waypoints.front().t_s;
  const double samples = duration_s * m.navigation.rate_hz;
  if (!(samples <= kMaxNavigationSamples))
    throw core::InputError(
        core::str("the mission lasts ", duration_s, " s: at rate_hz ", m.navigation.rate_hz,
                  " that is ", samples, " navigation samples, more than ", kMaxNavigationSamples),
        file.string());
  for (const Waypoint& w : m.waypoints)
    if (!(w.position_m.cwiseAbs().maxCoeff() <= kMaxDistanceM) || !(std::abs(w.t_s) <= kMaxTimeS))
      throw core::InputError(core::str("a waypoint at t = ", w.t_s, " s lies beyond ",
                                       kMaxDistanceM, " m or ", kMaxTimeS, " s"),
                             file.string());
  return m;
}

MissionSpec loadMission(const std::filesystem::path& file) {
  return parseMission(core::readFile(file), file);
}

}  // namespace pipescan::sim
