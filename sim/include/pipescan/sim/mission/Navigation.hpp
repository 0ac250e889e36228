#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "pipescan/sim/scanner/Scanner.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::sim {

/// A position jump of the estimate at a given time (a DVL multipath error, docs/scanner-model.md
/// §7).
struct NavigationJump {
  double t_s = 0.0;
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  ///< added to the estimated position, world
};

/// The navigation sensors and their errors. All zero: the estimate equals the truth.
struct NavigationConfig {
  double rate_hz = 10.0;        ///< dead-reckoning steps per second (DVL and AHRS sample rate)
  double dvl_noise_mps = 0.01;  ///< white noise per DVL axis, m/s
  Eigen::Vector3d dvl_bias_mps{0.002, -0.001, 0.0};  ///< constant DVL bias, body frame
  double dvl_dropout_rate_per_s = 0.01;              ///< losses of bottom lock per second
  double dvl_dropout_mean_s = 3.0;                   ///< mean length of a loss (exponential)
  double heading_noise_rad = 0.003;                  ///< AHRS heading white noise
  double attitude_noise_rad = 0.001;                 ///< AHRS roll and pitch white noise
  double depth_noise_m = 0.01;                       ///< pressure sensor white noise
  double jump_rate_per_s = 0.002;                    ///< multipath jumps in open water
  double jump_rate_near_wall_per_s = 0.05;           ///< ... within `near_wall_m` of a wall
  double near_wall_m = 1.0;                          ///< distance to a wall that counts as near
  double jump_sigma_m = 0.25;                        ///< horizontal jump size, per axis
  std::vector<NavigationJump> forced_jumps;          ///< jumps at given times (tests, what-ifs)
  /// Losses of bottom lock at given times, [start, end) in s (a transit over deep water).
  std::vector<std::pair<double, double>> forced_dropouts;
};

/// One dead-reckoning step: the true and the estimated T_world_body.
struct NavigationSample {
  double t_s = 0.0;
  Eigen::Isometry3d T_world_body_true = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_body_estimate = Eigen::Isometry3d::Identity();
  bool dvl_valid = true;  ///< false while the DVL has lost bottom lock
};

/// What the navigation did: its samples and the events that shaped its error.
struct NavigationLog {
  std::vector<NavigationSample> samples;
  std::vector<NavigationJump> jumps;  ///< every jump applied (random and forced), in time order
  std::vector<std::pair<double, double>> dropouts;  ///< DVL losses, [start, end) in s
};

/// Dead reckoning along `truth` from t0 to t1: DVL body velocities (noise, bias, dropouts
/// during which the last velocity is held) rotated by the AHRS attitude (noise), depth from
/// the pressure sensor, and position jumps (more often near the tank's walls). Starts at the
/// true pose. Every draw comes from `seed`.
NavigationLog simulateNavigation(const PoseSource& truth, double t0, double t1, const Tank& tank,
                                 const NavigationConfig& config, std::uint64_t seed);

/// The estimate as a pose source (linear in position, slerp in orientation between samples).
class NavigationEstimate final : public PoseSource {
 public:
  explicit NavigationEstimate(const NavigationLog& log) : log_(log) {}
  Eigen::Isometry3d T_world_body(double t) const override;

 private:
  const NavigationLog& log_;
};

}  // namespace pipescan::sim
