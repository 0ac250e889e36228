#pragma once

#include <Eigen/Geometry>

#include "pipescan/recognition/slam/PoseGraph.hpp"

namespace pipescan::recognition {

/// What the vehicle's navigation errs by, as its sensors' data sheets (or the simulator's
/// navigation settings) give it: the odometry factors' and the priors' covariances follow.
struct NavigationNoise {
  double rate_hz = 10.0;             ///< DVL and AHRS samples per second
  double dvl_noise_mps = 0.01;       ///< white noise per DVL axis, m/s
  double dvl_bias_mps = 0.0022;      ///< size of the DVL's constant bias, m/s
  double heading_noise_rad = 0.003;  ///< AHRS heading white noise
  /// Whether the AHRS's heading is absolute (magnetometer or gyrocompass: white noise, no
  /// drift), so that each scan's heading is a prior; false: only roll and pitch are.
  bool absolute_heading = true;
  double attitude_noise_rad = 0.001;  ///< AHRS roll and pitch white noise
  double depth_noise_m = 0.01;        ///< pressure sensor white noise
  /// While the DVL has lost bottom lock the last velocity is held: how far that strays from the
  /// true velocity as the vehicle turns and changes speed, m/s.
  double held_velocity_error_mps = 0.05;
  /// The DVL's multipath jumps (the position estimate steps by this per horizontal axis, m),
  /// at most this often (near walls), per s: not noise to average but a step to expect.
  double jump_sigma_m = 0.25;
  double jump_rate_per_s = 0.05;
};

/// The odometry's 1-sigma from scan to scan, `dt_s` apart, `dvl_lost_s` of it without bottom
/// lock: the DVL's white noise integrated (a random walk, sigma * sqrt(dt / rate)), its bias
/// (unless the graph estimates it) and the held velocity's error growing with time, the
/// heading's white noise at both ends.
MotionSigmas motionSigmas(const NavigationNoise& noise, double dt_s, double dvl_lost_s,
                          bool bias_estimated = false);

/// How far a scan `dt_s` after the last placed one may be from its prediction because of a
/// jump, m: 3 sigma of a jump's horizontal size when one is likely enough in dt_s (1 %), else 0.
double jumpBound(const NavigationNoise& noise, double dt_s);

/// The absolute attitude and depth of a scan placed by navigation at
/// `T_map_scanner_nav`.
AbsolutePrior absolutePrior(const NavigationNoise& noise,
                            const Eigen::Isometry3d& T_map_scanner_nav);

}  // namespace pipescan::recognition
