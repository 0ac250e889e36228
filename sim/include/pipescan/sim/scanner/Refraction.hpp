#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <optional>

namespace pipescan::sim {
namespace kernels {
struct Port;
}

/// Vector form of Snell's law (docs/scanner-model.md §3). `d` unit incoming direction, `n` unit
/// normal facing the incoming side (n.d < 0), eta = n1 / n2. Empty on total internal reflection.
std::optional<Eigen::Vector3d> refract(const Eigen::Vector3d& d, const Eigen::Vector3d& n,
                                       double eta);

/// A flat viewport: a glass slab between the air inside the housing and the water.
struct FlatPort {
  Eigen::Vector3d point = Eigen::Vector3d(0, 0, 0.05);  ///< on the inner (air) face, scanner frame
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();    ///< unit, from the air into the water
  double thickness_m = 0.012;                           ///< glass thickness tau
  double n_air = 1.0;                                   ///< refractive index inside the housing
  double n_glass = 1.49;                                ///< acrylic
  double n_water = 1.333;
};

/// A ray in water: where it leaves the port's outer face and its unit direction.
struct WaterRay {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;
};

/// Traces an air ray from `origin` (inside the housing) through the port into the water.
/// Empty when the ray misses the port's side or is totally reflected.
std::optional<WaterRay> throughPort(const FlatPort& port, const Eigen::Vector3d& origin,
                                    const Eigen::Vector3d& direction);

/// The refracted path from a water point X back to the centre `center` behind the port
/// (docs/scanner-model.md §4.4): the unit air direction leaving `center` toward X, and the point
/// where the path crosses the port's outer face. Solved in one dimension for the Snell
/// invariant s = n sin(phi) by safeguarded Newton. Empty when X is not in front of the port.
struct PortPath {
  Eigen::Vector3d air_direction;
  Eigen::Vector3d outer_point;
};
std::optional<PortPath> pathToCenter(const FlatPort& port, const Eigen::Vector3d& center,
                                     const Eigen::Vector3d& water_point);

/// A port with the ratios every ray through it needs worked out once: the scanner's hot
/// paths trace millions of rays through the same two ports. Same results as the functions
/// above (which build one of these per call).
class PortOptics {
 public:
  explicit PortOptics(const FlatPort& port);
  std::optional<WaterRay> trace(const Eigen::Vector3d& origin,
                                const Eigen::Vector3d& unit_direction) const;
  /// trace() for n rays from one origin: out[i] for unit_directions[i], with a zero direction
  /// where trace() gives nothing.
  void traceMany(const Eigen::Vector3d& origin, const Eigen::Vector3d* unit_directions,
                 std::size_t n, WaterRay* out) const;
  std::optional<PortPath> pathToCenter(const Eigen::Vector3d& center,
                                       const Eigen::Vector3d& water_point) const;
  /// pathToCenter for n points at once (out[i] for water_points[i]).
  void pathsToCenter(const Eigen::Vector3d& center, const Eigen::Vector3d* water_points,
                     std::size_t n, std::optional<PortPath>* out) const;
  const FlatPort& port() const { return port_; }
  /// The port as the vectorised kernels take it (sim/src/ScanKernels.hpp).
  kernels::Port kernelPort() const;

 private:
  // The one-ray form (trace); traceMany runs the same formulas vectorised in
  // sim/src/ScanKernels.cpp (a test checks that the two agree bit for bit).
  bool traceInto(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                 WaterRay& out) const {
    // Both faces are parallel, so the tangential part of n d is the same in every medium
    // (the Snell invariant): each medium's direction follows from it without tracing the
    // refractions one by one (the same as refract() twice, a third of the work).
    const Eigen::Vector3d& N = port_.normal;
    const double along = direction.dot(N);
    if (along <= 0.0) return false;
    const Eigen::Vector3d tangential = direction - along * N;
    const double sin2_air = tangential.squaredNorm();
    const double cos2_glass = 1.0 - r_glass_ * r_glass_ * sin2_air;
    const double cos2_water = 1.0 - r_water_ * r_water_ * sin2_air;
    if (cos2_glass < 0.0 || cos2_water < 0.0) return false;  // total internal reflection
    const double to_inner = (port_.point - origin).dot(N);
    const double tau = port_.thickness_m;
    out.origin = origin + (to_inner / along) * direction + tau * N +
                 (tau * r_glass_ / std::sqrt(cos2_glass)) * tangential;
    out.direction = r_water_ * tangential + std::sqrt(cos2_water) * N;
    return true;
  }

  FlatPort port_;
  double r_glass_, r_water_;         // n_air / n_glass, n_air / n_water
  double inv_na_, inv_ng_, inv_nw_;  // 1 / n
  double s_max_;                     // the largest Snell invariant every medium passes
};

}  // namespace pipescan::sim
