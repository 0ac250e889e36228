#pragma once

// The scanner's per-ray arithmetic (the ports, the fan, the projection into the camera, the
// return strength, the exact reconstruction) as loops over plain arrays, vectorised for the
// processor the program runs on: each kernel is built for AVX-512, AVX2 and the x86-64
// baseline, and the loader picks one. All use the same elementwise IEEE operations without
// fused multiply-adds, so every processor gets the same bits (a test checks the baseline
// against the clone this machine runs). Kept free of Eigen on purpose: Eigen's inline
// templates built into an AVX clone would disagree with the same templates elsewhere (their
// alignment differs). Points and directions are passed as x y z triples, exactly how arrays
// of Eigen::Vector3d lie in memory.

#include <cstddef>
#include <cstdint>

namespace pipescan::sim::kernels {

/// A flat port as the kernels see it (PortOptics fills it in).
struct Port {
  double normal[3] = {0, 0, 1};               ///< unit, from the air into the water
  double point[3] = {0, 0, 0};                ///< on the inner face
  double tau_m = 0;                           ///< glass thickness
  double r_glass = 1, r_water = 1;            ///< n_air / n_glass, n_air / n_water
  double inv_na = 1, inv_ng = 1, inv_nw = 1;  ///< 1 / n
  double n_water = 1;
  double s_max = 1;  ///< the largest Snell invariant every medium passes
};

/// The camera behind its port: pinhole intrinsics (pixels; pixel (u, v) looks along
/// ((u - cx) / fx, (v - cy) / fy, 1)) and the image size.
struct Image {
  double fx = 1, fy = 1, cx = 0, cy = 0, width = 0, height = 0;
};

/// One line's laser sheet: fan rays leave the mirror at `mirror` along central + tan(alpha) axis
/// (normalised) into the laser port.
struct Sheet {
  double mirror[3] = {0, 0, 0};
  double central[3] = {0, 0, 1};
  double axis[3] = {0, 1, 0};
  double max_tan = 1;  ///< a root beyond this fan tangent is spurious
};

/// A fan's closest hits as arrays, one entry per ray (Embree's, as embree::BatchHits holds them).
struct FanHits {
  const float* range = nullptr;       ///< distance along the unit direction
  const unsigned* surface = nullptr;  ///< what was struck, a Surfaces index (beyond: no hit)
  const float* ng_x = nullptr;        ///< unnormalised geometric normal in the surface's frame
  const float* ng_y = nullptr;
  const float* ng_z = nullptr;
};

/// The surfaces a fan can strike, by index.
struct Surfaces {
  const double* rotation = nullptr;  ///< 9 per surface: row-major, its frame to the fan's
  const double* albedo = nullptr;
  std::size_t count = 0;
};

/// What the exact reconstruction made of a pixel.
enum ReconstructionStatus : std::uint8_t {
  kNoCameraRay = 0,  ///< the pixel's ray does not leave the camera port
  kNoPoint = 1,      ///< no root of the search, or a spurious one
  kPoint = 2,        ///< points[3 i .. 3 i + 2] holds the point
};

#include "ScanKernelsApi.inc"

/// The coordinates of a std::vector of fixed-size vectors (Eigen's lie as x y z triples) as a
/// kernel takes them; nullptr for an empty one, which has no first element to point into.
template <typename Vectors>
auto coordinates(Vectors& v) -> decltype(v.data()->data()) {
  return v.empty() ? nullptr : v.data()->data();
}

}  // namespace pipescan::sim::kernels
