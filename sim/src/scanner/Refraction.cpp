#include "pipescan/sim/scanner/Refraction.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "ScanKernels.hpp"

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
  static_assert(sizeof(WaterRay) == 6 * sizeof(double), "the kernels read rays as 6 doubles");
  if (n == 0) return;
  kernels::tracePort(kernelPort(), origin.data(), directions->data(), n, out->origin.data());
}

std::optional<PortPath> PortOptics::pathToCenter(const Eigen::Vector3d& center,
                                                 const Eigen::Vector3d& X) const {
  std::optional<PortPath> out;
  pathsToCenter(center, &X, 1, &out);
  return out;
}

void PortOptics::pathsToCenter(const Eigen::Vector3d& center, const Eigen::Vector3d* X,
                               std::size_t n, std::optional<PortPath>* out) const {
  static_assert(sizeof(PortPath) == 6 * sizeof(double), "the kernels write paths as 6 doubles");
  if (n == 0) return;
  thread_local std::vector<PortPath> paths;
  thread_local std::vector<std::uint8_t> ok;
  paths.resize(n);
  ok.resize(n);
  kernels::pathsToCenter(kernelPort(), center.data(), X->data(), n,
                         paths.data()->air_direction.data(), ok.data());
  for (std::size_t i = 0; i < n; ++i) {
    if (ok[i])
      out[i] = paths[i];
    else
      out[i].reset();
  }
}

kernels::Port PortOptics::kernelPort() const {
  kernels::Port k;
  for (int i = 0; i < 3; ++i) {
    k.normal[i] = port_.normal[i];
    k.point[i] = port_.point[i];
  }
  k.tau_m = port_.thickness_m;
  k.r_glass = r_glass_;
  k.r_water = r_water_;
  k.inv_na = inv_na_;
  k.inv_ng = inv_ng_;
  k.inv_nw = inv_nw_;
  k.n_water = port_.n_water;
  k.s_max = s_max_;
  return k;
}

}  // namespace pipescan::sim
