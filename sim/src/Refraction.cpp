#include "pipescan/sim/Refraction.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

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
                                     const Eigen::Vector3d& X, double* warm_s) {
  return PortOptics(port).pathToCenter(center, X, warm_s);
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
  // Both faces are parallel, so the tangential part of n d is the same in every medium
  // (the Snell invariant): each medium's direction follows from it without tracing the
  // refractions one by one (the same as refract() twice, a third of the work).
  const Eigen::Vector3d& N = port_.normal;
  const double along = direction.dot(N);
  if (along <= 0.0) return std::nullopt;
  const Eigen::Vector3d tangential = direction - along * N;
  const double sin2_air = tangential.squaredNorm();
  const double cos2_glass = 1.0 - r_glass_ * r_glass_ * sin2_air;
  const double cos2_water = 1.0 - r_water_ * r_water_ * sin2_air;
  if (cos2_glass < 0.0 || cos2_water < 0.0) return std::nullopt;  // total internal reflection
  const double to_inner = (port_.point - origin).dot(N);
  const double tau = port_.thickness_m;
  const Eigen::Vector3d p2 = origin + (to_inner / along) * direction + tau * N +
                             (tau * r_glass_ / std::sqrt(cos2_glass)) * tangential;
  return WaterRay{p2, r_water_ * tangential + std::sqrt(cos2_water) * N};
}

std::optional<PortPath> PortOptics::pathToCenter(const Eigen::Vector3d& center,
                                                 const Eigen::Vector3d& X, double* warm_s) const {
  const Eigen::Vector3d& N = port_.normal;
  const double d_air = (port_.point - center).dot(N);
  const Eigen::Vector3d cx = X - center;
  const double tau = port_.thickness_m;
  const double d_water = cx.dot(N) - d_air - tau;
  if (d_air <= 0.0 || d_water <= 0.0) return std::nullopt;
  const Eigen::Vector3d radial = cx - cx.dot(N) * N;
  const double r = radial.norm();
  // f(s) = d_air tan(asin(s/na)) + tau tan(asin(s/ng)) + d_w tan(asin(s/nw)) - r rises
  // monotonically on [0, s_max): Newton from the paraxial guess, kept inside a bracket.
  double lo = 0.0, hi = s_max_ * (1.0 - 1e-12);
  double s =
      warm_s && *warm_s > lo && *warm_s < hi
          ? *warm_s
          : std::min(r / (d_air * inv_na_ + tau * inv_ng_ + d_water * inv_nw_), 0.5 * (lo + hi));
  for (int i = 0; i < 60; ++i) {
    // tan(asin(x)) = x q and its derivative q^3, with q = 1 / sqrt(1 - x^2).
    const double xa = s * inv_na_, xg = s * inv_ng_, xw = s * inv_nw_;
    const double qa = 1.0 / std::sqrt(1.0 - xa * xa), qg = 1.0 / std::sqrt(1.0 - xg * xg),
                 qw = 1.0 / std::sqrt(1.0 - xw * xw);
    const double f = d_air * xa * qa + tau * xg * qg + d_water * xw * qw - r;
    if (std::abs(f) < 1e-13) break;  // 0.1 pm off in r: far below any other error
    if (f > 0)
      hi = s;
    else
      lo = s;
    const double df = d_air * inv_na_ * qa * qa * qa + tau * inv_ng_ * qg * qg * qg +
                      d_water * inv_nw_ * qw * qw * qw;
    double next = s - f / df;
    if (!(next > lo && next < hi)) {
      next = 0.5 * (lo + hi);
    } else if (std::abs(next - s) < 1e-9 * s_max_) {
      // Newton converges quadratically: after a step this small the next would move s by
      // about its square (1e-18), so this one is final without another evaluation.
      s = next;
      break;
    }
    s = next;
  }
  if (warm_s) *warm_s = s;
  const Eigen::Vector3d rho = r > 0.0 ? Eigen::Vector3d(radial / r) : Eigen::Vector3d::Zero();
  const double sin_air = s * inv_na_, sin_glass = s * inv_ng_;
  const double cos_air = std::sqrt(1.0 - sin_air * sin_air),
               cos_glass = std::sqrt(1.0 - sin_glass * sin_glass);
  const Eigen::Vector3d air = cos_air * N + sin_air * rho;
  // Along N the path crosses d_air of air and tau of glass; sideways it moves by tan(phi) each.
  const Eigen::Vector3d p2 =
      center + (d_air + tau) * N + (d_air * sin_air / cos_air + tau * sin_glass / cos_glass) * rho;
  return PortPath{air, p2};
}

}  // namespace pipescan::sim
