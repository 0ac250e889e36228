#include "pipescan/sim/Refraction.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace pipescan::sim {
namespace {

// tan(asin(x)) and its derivative in x, for 0 <= x < 1.
double tanAsin(double x) {
  return x / std::sqrt(1.0 - x * x);
}
double tanAsinDerivative(double x) {
  const double c2 = 1.0 - x * x;
  return 1.0 / (c2 * std::sqrt(c2));
}

}  // namespace

std::optional<Eigen::Vector3d> refract(const Eigen::Vector3d& d, const Eigen::Vector3d& n,
                                       double eta) {
  const double c = -n.dot(d);
  const double k = 1.0 - eta * eta * (1.0 - c * c);
  if (k < 0.0) return std::nullopt;
  return Eigen::Vector3d(eta * d + (eta * c - std::sqrt(k)) * n);
}

std::optional<WaterRay> throughPort(const FlatPort& port, const Eigen::Vector3d& origin,
                                    const Eigen::Vector3d& direction) {
  const Eigen::Vector3d& N = port.normal;
  const double along = direction.dot(N);
  if (along <= 0.0) return std::nullopt;
  const double to_inner = (port.point - origin).dot(N);
  const Eigen::Vector3d p1 = origin + (to_inner / along) * direction;
  const auto in_glass = refract(direction, -N, port.n_air / port.n_glass);
  if (!in_glass) return std::nullopt;
  const Eigen::Vector3d p2 = p1 + (port.thickness_m / in_glass->dot(N)) * *in_glass;
  const auto in_water = refract(*in_glass, -N, port.n_glass / port.n_water);
  if (!in_water) return std::nullopt;
  return WaterRay{p2, in_water->normalized()};
}

std::optional<PortPath> pathToCenter(const FlatPort& port, const Eigen::Vector3d& center,
                                     const Eigen::Vector3d& X, double* warm_s) {
  const Eigen::Vector3d& N = port.normal;
  const double d_air = (port.point - center).dot(N);
  const Eigen::Vector3d cx = X - center;
  const double d_water = cx.dot(N) - d_air - port.thickness_m;
  if (d_air <= 0.0 || d_water <= 0.0) return std::nullopt;
  const Eigen::Vector3d radial = cx - cx.dot(N) * N;
  const double r = radial.norm();
  const double na = port.n_air, ng = port.n_glass, nw = port.n_water;
  const double tau = port.thickness_m;
  // f(s) = d_air tan(asin(s/na)) + tau tan(asin(s/ng)) + d_w tan(asin(s/nw)) - r rises
  // monotonically on [0, s_max): Newton from the paraxial guess, kept inside a bracket.
  const double s_max = std::min({na, ng, nw});
  double lo = 0.0, hi = s_max * (1.0 - 1e-12);
  double s = warm_s && *warm_s > lo && *warm_s < hi
                 ? *warm_s
                 : std::min(r / (d_air / na + tau / ng + d_water / nw), 0.5 * (lo + hi));
  for (int i = 0; i < 60; ++i) {
    const double f =
        d_air * tanAsin(s / na) + tau * tanAsin(s / ng) + d_water * tanAsin(s / nw) - r;
    if (std::abs(f) < 1e-13) break;  // 0.1 pm off in r: far below any other error
    if (f > 0)
      hi = s;
    else
      lo = s;
    const double df = d_air / na * tanAsinDerivative(s / na) +
                      tau / ng * tanAsinDerivative(s / ng) +
                      d_water / nw * tanAsinDerivative(s / nw);
    double next = s - f / df;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - s) < 1e-15) {
      s = next;
      break;
    }
    s = next;
  }
  if (warm_s) *warm_s = s;
  const Eigen::Vector3d rho = r > 0.0 ? Eigen::Vector3d(radial / r) : Eigen::Vector3d::Zero();
  auto direction = [&](double n) {
    const double sin_phi = s / n;
    return Eigen::Vector3d(std::sqrt(1.0 - sin_phi * sin_phi) * N + sin_phi * rho);
  };
  const Eigen::Vector3d air = direction(na), glass = direction(ng);
  const Eigen::Vector3d p1 = center + (d_air / air.dot(N)) * air;
  const Eigen::Vector3d p2 = p1 + (tau / glass.dot(N)) * glass;
  return PortPath{air, p2};
}

}  // namespace pipescan::sim
