#include "pipescan/sim/mission/Navigation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/core/Rpy.hpp"
#include "pipescan/sim/mission/Trajectory.hpp"

namespace pipescan::sim {
namespace {

// The navigation's draws come from their own stream of the mission seed.
constexpr std::uint64_t kNavigationStream = 1ull << 62;

double wallDistance(const Tank& tank, const Eigen::Vector3d& p) {
  if (!tank.walls) return std::numeric_limits<double>::infinity();
  return std::min(0.5 * tank.size_m.x() - std::abs(p.x()), 0.5 * tank.size_m.y() - std::abs(p.y()));
}

}  // namespace

NavigationLog simulateNavigation(const PoseSource& truth, double t0, double t1, const Tank& tank,
                                 const NavigationConfig& c, std::uint64_t seed) {
  PIPESCAN_CHECK(c.rate_hz > 0);
  PIPESCAN_CHECK(t1 >= t0);
  const double dt = 1.0 / c.rate_hz;
  const auto steps = static_cast<std::size_t>(std::ceil((t1 - t0) * c.rate_hz - 1e-9));
  core::Rng rng(seed, kNavigationStream);
  NavigationLog log;
  log.samples.reserve(steps + 1);

  NavigationSample s;
  s.t_s = t0;
  s.T_world_body_true = truth.T_world_body(t0);
  s.T_world_body_estimate = s.T_world_body_true;  // the mission starts from a known pose
  log.samples.push_back(s);
  Eigen::Vector3d position_estimate = s.T_world_body_true.translation();
  Eigen::Matrix3d R_estimate = s.T_world_body_true.linear();
  Eigen::Vector3d held_velocity = Eigen::Vector3d::Zero();
  bool have_velocity = false;
  double dropout_until = -std::numeric_limits<double>::infinity();

  for (std::size_t j = 1; j <= steps; ++j) {
    const NavigationSample& prev = log.samples.back();
    const double t = t0 + static_cast<double>(j) * dt;
    const Eigen::Isometry3d T_true = truth.T_world_body(t);
    // A fixed number of draws per step: changing one error's size leaves the others' draws.
    const Eigen::Vector3d n_dvl(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Vector3d n_att(rng.normal(), rng.normal(), rng.normal());
    const double n_depth = rng.normal();
    const double u_dropout = rng.uniform(), u_length = rng.uniform();
    const double u_jump = rng.uniform();
    const Eigen::Vector2d n_jump(rng.normal(), rng.normal());

    // DVL: the body velocity over the step, as measured; held while bottom lock is lost.
    if (t - dt >= dropout_until && u_dropout < c.dvl_dropout_rate_per_s * dt) {
      dropout_until = t - dt - c.dvl_dropout_mean_s * std::log1p(-u_length);
      log.dropouts.emplace_back(t - dt, dropout_until);
    }
    bool forced = false;
    for (const auto& [from, to] : c.forced_dropouts) forced |= t - dt >= from && t - dt < to;
    const bool dvl_valid = !forced && t - dt >= dropout_until;
    const Eigen::Vector3d v_body = prev.T_world_body_true.linear().transpose() *
                                   (T_true.translation() - prev.T_world_body_true.translation()) /
                                   dt;
    if (dvl_valid || !have_velocity) {
      held_velocity = v_body + c.dvl_bias_mps + c.dvl_noise_mps * n_dvl;
      have_velocity = true;
    }
    // Dead reckoning in the horizontal plane with the previous step's attitude estimate.
    const Eigen::Vector3d step = R_estimate * held_velocity * dt;
    position_estimate.x() += step.x();
    position_estimate.y() += step.y();
    position_estimate.z() = T_true.translation().z() + c.depth_noise_m * n_depth;

    // Multipath jumps: random (more often near a wall) and forced.
    const double rate = wallDistance(tank, T_true.translation()) < c.near_wall_m
                            ? c.jump_rate_near_wall_per_s
                            : c.jump_rate_per_s;
    if (u_jump < rate * dt) {
      const Eigen::Vector3d offset(c.jump_sigma_m * n_jump.x(), c.jump_sigma_m * n_jump.y(), 0.0);
      position_estimate += offset;
      log.jumps.push_back({t, offset});
    }
    for (const auto& forced : c.forced_jumps)
      if (forced.t_s > t - dt && forced.t_s <= t) {
        position_estimate += forced.offset_m;
        log.jumps.push_back({t, forced.offset_m});
      }

    // AHRS: absolute attitude with white noise.
    const Eigen::Vector3d rpy = core::rpyFromRotation(T_true.linear());
    R_estimate = orientationFromRpy(rpy.x() + c.attitude_noise_rad * n_att.x(),
                                    rpy.y() + c.attitude_noise_rad * n_att.y(),
                                    rpy.z() + c.heading_noise_rad * n_att.z())
                     .toRotationMatrix();

    NavigationSample next;
    next.t_s = t;
    next.T_world_body_true = T_true;
    next.T_world_body_estimate.linear() = R_estimate;
    next.T_world_body_estimate.translation() = position_estimate;
    next.dvl_valid = dvl_valid;
    log.samples.push_back(next);
  }
  for (const auto& d : c.forced_dropouts)
    if (d.first < t1 && d.second > t0) log.dropouts.push_back(d);
  std::sort(log.dropouts.begin(), log.dropouts.end());
  return log;
}

Eigen::Isometry3d NavigationEstimate::T_world_body(double t) const {
  const auto& s = log_.samples;
  PIPESCAN_CHECK(!s.empty());
  if (t <= s.front().t_s) return s.front().T_world_body_estimate;
  if (t >= s.back().t_s) return s.back().T_world_body_estimate;
  const auto it = std::upper_bound(s.begin(), s.end(), t,
                                   [](double v, const NavigationSample& x) { return v < x.t_s; });
  const NavigationSample& b = *it;
  const NavigationSample& a = *(it - 1);
  const double f = (t - a.t_s) / (b.t_s - a.t_s);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Quaterniond qa(a.T_world_body_estimate.linear()),
      qb(b.T_world_body_estimate.linear());
  T.linear() = qa.slerp(f, qb).toRotationMatrix();
  T.translation() =
      (1 - f) * a.T_world_body_estimate.translation() + f * b.T_world_body_estimate.translation();
  return T;
}

}  // namespace pipescan::sim
