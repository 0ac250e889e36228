#include "pipescan/sim/Refraction.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

namespace pipescan::sim {
std::optional<Eigen::Vector3d> refract(const Eigen::Vector3d& d, const Eigen::Vector3d& n,
                                       double eta) {
  const double c = -n.dot(d);
  const double k = 1.0 - eta * eta * (1.0 - c * c);
  if (k < 0.0) return std::nullopt;
  return Eigen::Vector3d(eta * d + (eta * c - std::sqrt(k)) * n);
}

std::optional<WaterRay> throughPort(const FlatPort& port, const Eigen::Vector3d& origin,
                                    const Eigen::Vector3d& direction) {
  return PortOptics(port).trace(origin, direction);
}

std::optional<PortPath> pathToCenter(const FlatPort& port, const Eigen::Vector3d& center,
                                     const Eigen::Vector3d& X) {
  return PortOptics(port).pathToCenter(center, X);
}

PortOptics::PortOptics(const FlatPort& port)
    : port_(port),
      r_glass_(port.n_air / port.n_glass),
      r_water_(port.n_air / port.n_water),
      inv_na_(1.0 / port.n_air),
      inv_ng_(1.0 / port.n_glass),
      inv_nw_(1.0 / port.n_water),
      s_max_(std::min({port.n_air, port.n_glass, port.n_water})) {}

std::optional<WaterRay> PortOptics::trace(const Eigen::Vector3d& origin,
                                          const Eigen::Vector3d& direction) const {
  WaterRay ray;
  if (!traceInto(origin, direction, ray)) return std::nullopt;
  return ray;
}

void PortOptics::traceMany(const Eigen::Vector3d& origin, const Eigen::Vector3d* directions,
                           std::size_t n, WaterRay* out) const {
  // One loop over independent rays: the processor overlaps their square roots and divisions.
  for (std::size_t i = 0; i < n; ++i)
    if (!traceInto(origin, directions[i], out[i])) out[i].direction.setZero();
}

namespace {

constexpr double kResidualM = 1e-13;  // 0.1 pm off in r: far below any other error

// One water point's Newton search for the Snell invariant s (see pathToCenter).
struct Lane {
  double d_water = 0, r = 0, s = 0, lo = 0, hi = 0;
  Eigen::Vector3d rho = Eigen::Vector3d::Zero();  // unit radial direction, or zero on the axis
  bool active = false;
};

}  // namespace

std::optional<PortPath> PortOptics::pathToCenter(const Eigen::Vector3d& center,
                                                 const Eigen::Vector3d& X) const {
  std::optional<PortPath> out;
  pathsToCenter(center, &X, 1, &out);
  return out;
}

void PortOptics::pathsToCenter(const Eigen::Vector3d& center, const Eigen::Vector3d* X,
                               std::size_t n, std::optional<PortPath>* out) const {
  // f(s) = d_air tan(asin(s/na)) + tau tan(asin(s/ng)) + d_w tan(asin(s/nw)) - r rises
  // monotonically on [0, s_max): safeguarded Newton, kept inside a bracket. The points are
  // solved in lockstep, a step of each per round, so that their square roots and divisions
  // overlap in the processor instead of each waiting on the one before.
  const Eigen::Vector3d& N = port_.normal;
  const double d_air = (port_.point - center).dot(N);
  const double tau = port_.thickness_m;
  thread_local std::vector<Lane> lanes;
  lanes.assign(n, Lane{});
  std::size_t active = 0;
  for (std::size_t i = 0; i < n; ++i) {
    out[i].reset();
    Lane& l = lanes[i];
    const Eigen::Vector3d cx = X[i] - center;
    l.d_water = cx.dot(N) - d_air - tau;
    if (d_air <= 0.0 || l.d_water <= 0.0) continue;
    const Eigen::Vector3d radial = cx - cx.dot(N) * N;
    l.r = radial.norm();
    if (l.r > 0.0) l.rho = radial / l.r;
    l.lo = 0.0;
    l.hi = s_max_ * (1.0 - 1e-12);
    // Water holds nearly all of the path: solve as if it held all of it, with the air and
    // glass as extra water of the same paraxial effect; Newton then starts within 1e-4.
    const double t = l.r / (l.d_water + (d_air * inv_na_ + tau * inv_ng_) * port_.n_water);
    l.s = std::min(port_.n_water * t / std::sqrt(1.0 + t * t), 0.5 * (l.lo + l.hi));
    l.active = true;
    ++active;
  }
  for (int round = 0; round < 60 && active > 0; ++round) {
    for (Lane& l : lanes) {
      if (!l.active) continue;
      // tan(asin(x)) = x q and its derivative q^3, with q = 1 / sqrt(1 - x^2).
      const double xa = l.s * inv_na_, xg = l.s * inv_ng_, xw = l.s * inv_nw_;
      const double qa = 1.0 / std::sqrt(1.0 - xa * xa), qg = 1.0 / std::sqrt(1.0 - xg * xg),
                   qw = 1.0 / std::sqrt(1.0 - xw * xw);
      const double f = d_air * xa * qa + tau * xg * qg + l.d_water * xw * qw - l.r;
      if (std::abs(f) < kResidualM) {
        l.active = false;
        --active;
        continue;
      }
      if (f > 0)
        l.hi = l.s;
      else
        l.lo = l.s;
      const double df = d_air * inv_na_ * qa * qa * qa + tau * inv_ng_ * qg * qg * qg +
                        l.d_water * inv_nw_ * qw * qw * qw;
      const double next = l.s - f / df;
      if (!(next > l.lo && next < l.hi)) {
        l.s = 0.5 * (l.lo + l.hi);
        continue;
      }
      // Newton converges quadratically: the residual after this step is about f''/2 times
      // its square. Below the tolerance the step is final without another evaluation.
      const double step = next - l.s;
      const double ddf = 3.0 * (d_air * inv_na_ * inv_na_ * xa * qa * qa * qa * qa * qa +
                                tau * inv_ng_ * inv_ng_ * xg * qg * qg * qg * qg * qg +
                                l.d_water * inv_nw_ * inv_nw_ * xw * qw * qw * qw * qw * qw);
      if (0.5 * ddf * step * step < kResidualM) {
        l.active = false;
        --active;
      }
      l.s = next;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Lane& l = lanes[i];
    if (!(l.hi > 0.0)) continue;  // not in front of the port
    const double sin_air = l.s * inv_na_, sin_glass = l.s * inv_ng_;
    const double cos_air = std::sqrt(1.0 - sin_air * sin_air),
                 cos_glass = std::sqrt(1.0 - sin_glass * sin_glass);
    // Along N the path crosses d_air of air and tau of glass; sideways it moves by tan(phi)
    // in each.
    const Eigen::Vector3d p2 = center + (d_air + tau) * N +
                               (d_air * sin_air / cos_air + tau * sin_glass / cos_glass) * l.rho;
    out[i] = PortPath{cos_air * N + sin_air * l.rho, p2};
  }
}

}  // namespace pipescan::sim
