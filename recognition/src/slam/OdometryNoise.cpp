#include "pipescan/recognition/slam/OdometryNoise.hpp"

#include <cmath>

namespace pipescan::recognition {

MotionSigmas motionSigmas(const NavigationNoise& noise, double dt_s, double dvl_lost_s,
                          bool bias_estimated) {
  const double dt = std::max(dt_s, 0.0), lost = std::clamp(dvl_lost_s, 0.0, dt);
  // Position by dead reckoning: each of dt * rate steps adds sigma_v / rate per axis.
  const double walk = noise.dvl_noise_mps * std::sqrt(dt / noise.rate_hz);
  const double bias = bias_estimated ? 0.0 : noise.dvl_bias_mps * dt;
  const double held = noise.held_velocity_error_mps * lost;
  MotionSigmas s;
  s.translation_m = std::sqrt(walk * walk + bias * bias + held * held + 1e-6);  // floor: 1 mm
  s.rotation_rad = std::sqrt(2.0) * std::max(noise.heading_noise_rad, noise.attitude_noise_rad);
  return s;
}

double jumpBound(const NavigationNoise& noise, double dt_s) {
  const double p_jump = 1.0 - std::exp(-noise.jump_rate_per_s * std::max(dt_s, 0.0));
  return p_jump >= 0.01 ? 3.0 * std::sqrt(2.0) * noise.jump_sigma_m : 0.0;
}

AbsolutePrior absolutePrior(const NavigationNoise& noise,
                            const Eigen::Isometry3d& T_map_scanner_nav) {
  AbsolutePrior p;
  p.q_map_scanner = Eigen::Quaterniond(T_map_scanner_nav.rotation());
  p.z_m = T_map_scanner_nav.translation().z();
  p.tilt_sigma_rad = std::max(noise.attitude_noise_rad, 1e-4);
  p.heading_sigma_rad = noise.absolute_heading ? std::max(noise.heading_noise_rad, 1e-4) : 0.0;
  p.z_sigma_m = std::max(noise.depth_noise_m, 1e-3);
  return p;
}

}  // namespace pipescan::recognition
