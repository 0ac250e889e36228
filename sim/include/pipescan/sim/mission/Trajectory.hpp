#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "pipescan/sim/scanner/Scanner.hpp"

namespace pipescan::sim {

/// A timestamped vehicle pose, T_world_body at t.
struct Waypoint {
  double t_s = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  bool scan = false;  ///< a scan starts when the vehicle reaches this waypoint
};

/// Body orientation from roll, pitch, yaw (radians): R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Quaterniond orientationFromRpy(double roll, double pitch, double yaw);

/// Passes through every waypoint: position by cubic Hermite segments (C1: Catmull-Rom
/// tangents, zero where the vehicle stops, i.e. next to a segment of zero length), orientation
/// by slerp. Before the first and after the last waypoint the pose is held.
class WaypointTrajectory final : public PoseSource {
 public:
  /// Waypoints in strictly increasing time; at least one.
  explicit WaypointTrajectory(std::vector<Waypoint> waypoints);
  Eigen::Isometry3d T_world_body(double t) const override;

  const std::vector<Waypoint>& waypoints() const { return waypoints_; }
  double startTime() const { return waypoints_.front().t_s; }
  double endTime() const { return waypoints_.back().t_s; }

 private:
  std::vector<Waypoint> waypoints_;
  std::vector<Eigen::Vector3d> tangents_;  // dp/dt at each waypoint, m/s
};

/// One degree of freedom of the residual station-keeping motion: a sine of this amplitude and
/// frequency with a random phase.
struct Oscillation {
  double amplitude = 0.0;     ///< m for surge, sway and heave; rad for yaw
  double frequency_hz = 0.1;  ///< cycles per second
};

/// The controller's residual motion around the commanded pose, in the body frame.
struct StationKeeping {
  Oscillation surge{0.02, 0.11};  ///< along the body's x (forward)
  Oscillation sway{0.02, 0.07};   ///< along the body's y (left)
  Oscillation heave{0.01, 0.13};  ///< along the body's z (up)
  Oscillation yaw{0.004, 0.05};   ///< about the body's z
};

/// The vehicle's true motion: the commanded trajectory plus the residual station-keeping
/// motion (phases drawn from the seed). Roll and pitch stay as commanded (the Girona 500 is
/// passively stable in both).
class VehicleTrajectory final : public PoseSource {
 public:
  VehicleTrajectory(WaypointTrajectory commanded, const StationKeeping& residual,
                    std::uint64_t seed);
  Eigen::Isometry3d T_world_body(double t) const override;

  const WaypointTrajectory& commanded() const { return commanded_; }

 private:
  WaypointTrajectory commanded_;
  std::array<Oscillation, 4> dof_;  // surge, sway, heave, yaw
  std::array<double, 4> phase_{};   // rad
};

/// An orbit (a circle or an ellipse) around a vertical axis, facing it, stopping at stations
/// evenly spaced in bearing. The height changes linearly from the first to the last station.
struct OrbitConfig {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();  ///< the axis, world x y
  double radius_x_m = 3.0;                             ///< semi-axis along world x
  double radius_y_m = 3.0;                             ///< semi-axis along world y
  double height_start_m = 2.0;                         ///< vehicle z at the first station
  double height_end_m = 2.0;                           ///< ... and at the last
  int stations = 12;                                   ///< scans, one per station
  double laps = 1.0;                                   ///< turns around the axis
  double start_angle_rad = -M_PI / 2;  ///< bearing of the first station from the axis
  double hold_s = 2.5;                 ///< time held at a station (a scan takes the profile's 2 s)
  double transit_s = 3.0;              ///< time from one station to the next
  double start_s = 0.0;                ///< arrival at the first station
};
std::vector<Waypoint> orbitWaypoints(const OrbitConfig& config);

/// Back-and-forth rows over a rectangle, stopping at stations along each row, heading along it.
struct LawnmowerConfig {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();  ///< rectangle centre, world x y
  Eigen::Vector2d size_m{4.0, 4.0};  ///< along the rows (x), across them (y), before `heading`
  double heading_rad = 0.0;          ///< direction of the first row in the world
  double height_m = 2.5;             ///< vehicle z
  int rows = 3;                      ///< number of rows (spacing = size.y / (rows - 1))
  int stations_per_row = 4;          ///< scans along each row, ends included
  double hold_s = 2.5;               ///< time held at a station
  double transit_s = 3.0;            ///< time from one station to the next
  double start_s = 0.0;              ///< arrival at the first station
};
std::vector<Waypoint> lawnmowerWaypoints(const LawnmowerConfig& config);

}  // namespace pipescan::sim
