#pragma once

// The scanner's per-ray optics as loops over plain arrays, vectorised for the processor the
// program runs on (AVX2 where there is one, SSE2 else: the same elementwise IEEE operations,
// so the same bits either way). Kept free of Eigen on purpose: a unit built for another
// instruction set must not instantiate Eigen's inline templates differently from the rest of
// the program (their alignment would disagree). Points and directions are passed as x y z
// triples, exactly how arrays of Eigen::Vector3d lie in memory.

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

/// Air rays from `origin` along unit `directions` through the port (PortOptics::trace): per ray
/// six numbers, the water ray's origin and unit direction (as in a WaterRay), with a zero
/// direction where the ray misses the port's side or is totally reflected.
void tracePort(const Port& port, const double origin[3], const double* directions, std::size_t n,
               double* rays);

/// A line's fan (ScannerGeometry::laserFan) in another frame: the air directions
/// weights[2 i] central + weights[2 i + 1] axis from `origin` through the port, then moved by
/// the rigid motion (R row-major, t) and rounded to float, as Embree takes them: three floats
/// each of origin and direction, all zero where the port reflects the ray totally.
void laserFan(const Port& port, const double origin[3], const double central[3],
              const double axis[3], const double* weights, std::size_t n, const double R[9],
              const double t[3], float* origins, float* directions);

/// The refracted paths from water points to `center` behind the port (PortOptics::pathToCenter):
/// per path six numbers, the unit air direction leaving the centre and the point on the outer
/// face (as in a PortPath), and ok[i] = 0 where the point is not in front of the port.
void pathsToCenter(const Port& port, const double center[3], const double* points, std::size_t n,
                   double* paths, std::uint8_t* ok);

/// The camera's image: pinhole intrinsics (pixels) and size.
struct Image {
  double fx = 1, fy = 1, cx = 0, cy = 0, width = 0, height = 0;
};

/// The refractive projection (ScannerGeometry::project) of n water points through the camera
/// port (camera centre at the origin): per point its pixel (u v), the point where its path
/// crosses the port's outer face (x y z), and ok[i] = 0 where the point is behind the port or
/// off the image.
void project(const Port& port, const Image& image, const double* points, std::size_t n,
             double* pixels, double* outer_points, std::uint8_t* ok);

/// The camera's pinhole behind its port: pixel (u, v) looks along ((u - cx) / fx, (v - cy) / fy,
/// 1).
struct Pinhole {
  double fx = 1, fy = 1, cx = 0, cy = 0;
};

/// One line's laser sheet: fan rays leave the mirror at `mirror` along central + tan(alpha) axis
/// (normalised) into the laser port.
struct Sheet {
  double mirror[3] = {0, 0, 0};
  double central[3] = {0, 0, 1};
  double axis[3] = {0, 1, 0};
  double max_tan = 1;  ///< a root beyond this fan tangent is spurious
};

/// What the exact reconstruction made of a pixel.
enum ReconstructionStatus : std::uint8_t {
  kNoCameraRay = 0,  ///< the pixel's ray does not leave the camera port
  kNoPoint = 1,      ///< no root of the search, or a spurious one
  kPoint = 2,        ///< points[3 i .. 3 i + 2] holds the point
};

/// The exact reconstruction (ScannerModel.cpp) of n pixels (u v pairs) of one line: where each
/// pixel's camera ray meets the sheet, searched by secant steps on the fan tangent from
/// starts[i] and starts[i] + 1e-6, within 1 nm between the rays.
void reconstructExact(const Port& camera_port, const Port& laser_port, const Pinhole& camera,
                      const Sheet& sheet, const double* pixels, const double* starts, std::size_t n,
                      double* points, std::uint8_t* status);

/// Return strength (scanner-model.md §4.5: albedo, incidence, two-way attenuation exp(-2 c R),
/// spreading 1/R^2) of the n rays of a fan, given per ray its float origin and unit direction,
/// the struck surface's normal (x y z, any length) and albedo, and the range R (NaN where the
/// ray hit nothing: then the intensity is NaN too). Also the hit points (x y z) and the same
/// points moved by the rigid motion (R_move row-major, t_move).
void fanReturns(const float* origins, const float* directions, const double* normals,
                const double* albedo, const double* range, double attenuation_per_m, std::size_t n,
                const double R_move[9], const double t_move[3], double* intensity, double* points,
                double* moved_points);

/// e^x for n values, within 2 ulp of the correctly rounded result, by the same elementwise
/// operations on every processor (so the same bits), and vectorised.
void exponential(const double* x, std::size_t n, double* out);

}  // namespace pipescan::sim::kernels
