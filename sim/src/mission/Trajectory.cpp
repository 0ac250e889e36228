#include "pipescan/sim/mission/Trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/Random.hpp"

namespace pipescan::sim {
namespace {

// Waypoints closer than this are the same place: the vehicle holds station between them.
constexpr double kSamePlaceM = 1e-9;
// The residual motion's phases come from their own stream of the mission seed.
constexpr std::uint64_t kResidualStream = (1ull << 62) + 1;

Eigen::Quaterniond facing(double yaw) {
  return orientationFromRpy(0.0, 0.0, yaw);
}

// Hold at `pose` for `hold_s`, then `transit_s` to the next station (added by the caller).
void addStation(std::vector<Waypoint>& out, double t, const Eigen::Vector3d& position, double yaw,
                double hold_s) {
  out.push_back({t, position, facing(yaw), true});
  out.push_back({t + hold_s, position, facing(yaw), false});
}

}  // namespace

Eigen::Quaterniond orientationFromRpy(double roll, double pitch, double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

WaypointTrajectory::WaypointTrajectory(std::vector<Waypoint> waypoints)
    : waypoints_(std::move(waypoints)) {
  PIPESCAN_CHECK(!waypoints_.empty());
  const std::size_t n = waypoints_.size();
  for (std::size_t i = 1; i < n; ++i) PIPESCAN_CHECK_LT(waypoints_[i - 1].t_s, waypoints_[i].t_s);
  for (auto& w : waypoints_) w.orientation.normalize();
  tangents_.assign(n, Eigen::Vector3d::Zero());
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector3d& a = waypoints_[i - 1].position_m;
    const Eigen::Vector3d& b = waypoints_[i].position_m;
    const Eigen::Vector3d& c = waypoints_[i + 1].position_m;
    // A stop next to a held segment keeps the vehicle from overshooting the station.
    if ((b - a).norm() < kSamePlaceM || (c - b).norm() < kSamePlaceM) continue;
    tangents_[i] = (c - a) / (waypoints_[i + 1].t_s - waypoints_[i - 1].t_s);
  }
}

Eigen::Isometry3d WaypointTrajectory::T_world_body(double t) const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (t <= waypoints_.front().t_s || waypoints_.size() == 1) {
    T.linear() = waypoints_.front().orientation.toRotationMatrix();
    T.translation() = waypoints_.front().position_m;
    return T;
  }
  if (t >= waypoints_.back().t_s) {
    T.linear() = waypoints_.back().orientation.toRotationMatrix();
    T.translation() = waypoints_.back().position_m;
    return T;
  }
  const auto it = std::upper_bound(waypoints_.begin(), waypoints_.end(), t,
                                   [](double v, const Waypoint& w) { return v < w.t_s; });
  const std::size_t i = static_cast<std::size_t>(it - waypoints_.begin()) - 1;
  const Waypoint &a = waypoints_[i], &b = waypoints_[i + 1];
  const double h = b.t_s - a.t_s;
  const double s = (t - a.t_s) / h;
  // Cubic Hermite basis.
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  T.translation() =
      h00 * a.position_m + h10 * h * tangents_[i] + h01 * b.position_m + h11 * h * tangents_[i + 1];
  T.linear() = a.orientation.slerp(s, b.orientation).toRotationMatrix();
  return T;
}

VehicleTrajectory::VehicleTrajectory(WaypointTrajectory commanded, const StationKeeping& residual,
                                     std::uint64_t seed)
    : commanded_(std::move(commanded)),
      dof_{residual.surge, residual.sway, residual.heave, residual.yaw} {
  core::Rng rng(seed, kResidualStream);
  for (double& phase : phase_) phase = rng.uniform(0.0, 2.0 * M_PI);
}

Eigen::Isometry3d VehicleTrajectory::T_world_body(double t) const {
  double v[4];
  for (int k = 0; k < 4; ++k)
    v[k] = dof_[k].amplitude * std::sin(2.0 * M_PI * dof_[k].frequency_hz * t + phase_[k]);
  Eigen::Isometry3d residual = Eigen::Isometry3d::Identity();
  residual.linear() = Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitZ()).toRotationMatrix();
  residual.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return commanded_.T_world_body(t) * residual;
}

std::vector<Waypoint> orbitWaypoints(const OrbitConfig& c) {
  PIPESCAN_CHECK(c.stations >= 1);
  std::vector<Waypoint> out;
  double t = c.start_s;
  for (int i = 0; i < c.stations; ++i) {
    const double f = c.stations > 1 ? static_cast<double>(i) / (c.stations - 1) : 0.0;
    const double bearing = c.start_angle_rad + 2.0 * M_PI * c.laps * i / c.stations;
    const double z = c.height_start_m + f * (c.height_end_m - c.height_start_m);
    const Eigen::Vector3d p(c.center_m.x() + c.radius_x_m * std::cos(bearing),
                            c.center_m.y() + c.radius_y_m * std::sin(bearing), z);
    const double facing_axis = std::atan2(c.center_m.y() - p.y(), c.center_m.x() - p.x());
    addStation(out, t, p, facing_axis, c.hold_s);
    t += c.hold_s + c.transit_s;
  }
  return out;
}

std::vector<Waypoint> lawnmowerWaypoints(const LawnmowerConfig& c) {
  PIPESCAN_CHECK(c.rows >= 1);
  PIPESCAN_CHECK(c.stations_per_row >= 1);
  const Eigen::Rotation2Dd R(c.heading_rad);
  std::vector<Waypoint> out;
  double t = c.start_s;
  for (int row = 0; row < c.rows; ++row) {
    const double y =
        c.rows > 1 ? c.size_m.y() * (static_cast<double>(row) / (c.rows - 1) - 0.5) : 0.0;
    const bool forward = row % 2 == 0;
    for (int j = 0; j < c.stations_per_row; ++j) {
      const int k = forward ? j : c.stations_per_row - 1 - j;
      const double x =
          c.stations_per_row > 1
              ? c.size_m.x() * (static_cast<double>(k) / (c.stations_per_row - 1) - 0.5)
              : 0.0;
      const Eigen::Vector2d xy = c.center_m + R * Eigen::Vector2d(x, y);
      addStation(out, t, Eigen::Vector3d(xy.x(), xy.y(), c.height_m),
                 c.heading_rad + (forward ? 0.0 : M_PI), c.hold_s);
      t += c.hold_s + c.transit_s;
    }
  }
  return out;
}

}  // namespace pipescan::sim
