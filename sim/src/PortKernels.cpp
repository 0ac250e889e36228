#include "PortKernels.hpp"

#include <cmath>
#include <vector>

// Every function here is built twice, for AVX2 and for the baseline, and the loader picks one
// for the processor. Neither may contract a * b + c into a fused multiply-add (neither target
// enables FMA), so both give the same bits as the scalar formulas they vectorise.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define PIPESCAN_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define PIPESCAN_VECTOR_CLONES
#endif

namespace pipescan::sim::kernels {
namespace {

constexpr double kResidualM = 1e-13;  // 0.1 pm off in r: far below any other error
constexpr int kMaxRounds = 60;

// The Newton search of each water point for its Snell invariant s (see pathsToCenter), as
// arrays: one entry per point.
struct Lanes {
  std::vector<double> d_water, r, s, lo, hi, done, rho;
  void resize(std::size_t n) {
    for (auto* v : {&d_water, &r, &s, &lo, &hi, &done}) v->resize(n);
    rho.resize(3 * n);
  }
};

struct NewtonConstants {
  double d_air, tau, inv_na, inv_ng, inv_nw;
};

// One safeguarded Newton round of each of n lanes; returns how many still search. Every value
// is read first and written last, and there is no branch, so that the loop vectorises; a lane
// that is done keeps its values.
PIPESCAN_VECTOR_CLONES
std::size_t newtonRound(NewtonConstants c, const double* __restrict d_water_of,
                        const double* __restrict r_of, double* __restrict s_of,
                        double* __restrict lo_of, double* __restrict hi_of,
                        double* __restrict done_of, std::size_t n) {
  const double d_air = c.d_air, tau = c.tau, inv_na = c.inv_na, inv_ng = c.inv_ng,
               inv_nw = c.inv_nw;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = s_of[i], d_water = d_water_of[i], r = r_of[i];
    const double lo0 = lo_of[i], hi0 = hi_of[i], done0 = done_of[i];
    // tan(asin(x)) = x q and its derivative q^3, with q = 1 / sqrt(1 - x^2).
    const double xa = s * inv_na, xg = s * inv_ng, xw = s * inv_nw;
    const double qa = 1.0 / std::sqrt(1.0 - xa * xa), qg = 1.0 / std::sqrt(1.0 - xg * xg),
                 qw = 1.0 / std::sqrt(1.0 - xw * xw);
    const double f = d_air * xa * qa + tau * xg * qg + d_water * xw * qw - r;
    const bool converged = std::abs(f) < kResidualM;
    const bool above = f > 0;
    const double hi = above ? s : hi0, lo = above ? lo0 : s;
    const double df = d_air * inv_na * qa * qa * qa + tau * inv_ng * qg * qg * qg +
                      d_water * inv_nw * qw * qw * qw;
    const double next = s - f / df;
    const bool inside = (next > lo) & (next < hi);
    // Newton converges quadratically: the residual after this step is about f''/2 times its
    // square. Below the tolerance the step is final without another evaluation.
    const double step = next - s;
    const double ddf = 3.0 * (d_air * inv_na * inv_na * xa * qa * qa * qa * qa * qa +
                              tau * inv_ng * inv_ng * xg * qg * qg * qg * qg * qg +
                              d_water * inv_nw * inv_nw * xw * qw * qw * qw * qw * qw);
    const bool final_step = inside & (0.5 * ddf * step * step < kResidualM);
    const bool active = (done0 == 0.0) & !converged;
    s_of[i] = active ? (inside ? next : 0.5 * (lo + hi)) : s;
    lo_of[i] = active ? lo : lo0;
    hi_of[i] = active ? hi : hi0;
    done_of[i] = (done0 != 0.0) | converged | final_step ? 1.0 : 0.0;
  }
  std::size_t active = 0;
  for (std::size_t i = 0; i < n; ++i) active += done_of[i] == 0.0;
  return active;
}

}  // namespace

PIPESCAN_VECTOR_CLONES
void tracePort(const Port& port, const double origin[3], const double* __restrict directions,
               std::size_t n, double* __restrict rays) {
  // Both faces are parallel, so the tangential part of n d is the same in every medium (the
  // Snell invariant): each medium's direction follows from it at once. (The constants are
  // copied so that the loop reads nothing its stores could change, and vectorises.)
  const double nx = port.normal[0], ny = port.normal[1], nz = port.normal[2];
  const double ox = origin[0], oy = origin[1], oz = origin[2];
  const double to_inner =
      (port.point[0] - ox) * nx + (port.point[1] - oy) * ny + (port.point[2] - oz) * nz;
  const double tau = port.tau_m, rg = port.r_glass, rw = port.r_water;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = directions[3 * i], dy = directions[3 * i + 1], dz = directions[3 * i + 2];
    const double along = dx * nx + dy * ny + dz * nz;
    const double tx = dx - along * nx, ty = dy - along * ny, tz = dz - along * nz;
    const double sin2_air = tx * tx + ty * ty + tz * tz;
    const double cos2_glass = 1.0 - rg * rg * sin2_air;
    const double cos2_water = 1.0 - rw * rw * sin2_air;
    // Missing the port's side or totally reflected: a zero direction.
    const bool ok = (along > 0.0) & (cos2_glass >= 0.0) & (cos2_water >= 0.0);
    const double a = to_inner / along, b = tau * rg / std::sqrt(cos2_glass);
    const double c = std::sqrt(cos2_water);
    double* __restrict ray = rays + 6 * i;
    ray[0] = ox + a * dx + tau * nx + b * tx;
    ray[1] = oy + a * dy + tau * ny + b * ty;
    ray[2] = oz + a * dz + tau * nz + b * tz;
    ray[3] = ok ? rw * tx + c * nx : 0.0;
    ray[4] = ok ? rw * ty + c * ny : 0.0;
    ray[5] = ok ? rw * tz + c * nz : 0.0;
  }
}

PIPESCAN_VECTOR_CLONES
void pathsToCenter(const Port& port, const double center[3], const double* __restrict points,
                   std::size_t n, double* __restrict paths, std::uint8_t* __restrict ok) {
  // f(s) = d_air tan(asin(s/na)) + tau tan(asin(s/ng)) + d_w tan(asin(s/nw)) - r rises
  // monotonically on [0, s_max): safeguarded Newton, kept inside a bracket. All points take
  // their rounds together; the few left after the common ones finish on their own.
  const double nx = port.normal[0], ny = port.normal[1], nz = port.normal[2];
  const double cx = center[0], cy = center[1], cz = center[2];
  const double d_air =
      (port.point[0] - cx) * nx + (port.point[1] - cy) * ny + (port.point[2] - cz) * nz;
  const double tau = port.tau_m;
  const double inv_na = port.inv_na, inv_ng = port.inv_ng, inv_nw = port.inv_nw;
  const double nw = port.n_water, hi_start = port.s_max * (1.0 - 1e-12);
  // Water holds nearly all of the path: the start solves as if it held all of it, with the
  // air and glass as extra water of the same paraxial effect; Newton then starts within 1e-4.
  const double extra_water = (d_air * inv_na + tau * inv_ng) * nw;
  thread_local Lanes l;
  l.resize(n);
  {
    double* __restrict d_water_of = l.d_water.data();
    double* __restrict r_of = l.r.data();
    double* __restrict s_of = l.s.data();
    double* __restrict lo_of = l.lo.data();
    double* __restrict hi_of = l.hi.data();
    double* __restrict done_of = l.done.data();
    double* __restrict rho = l.rho.data();
    for (std::size_t i = 0; i < n; ++i) {
      const double x = points[3 * i] - cx, y = points[3 * i + 1] - cy, z = points[3 * i + 2] - cz;
      const double along = x * nx + y * ny + z * nz;
      const double d_water = along - d_air - tau;
      const bool front = (d_air > 0.0) & (d_water > 0.0);
      const double rx = x - along * nx, ry = y - along * ny, rz = z - along * nz;
      const double r = std::sqrt(rx * rx + ry * ry + rz * rz);
      const bool off_axis = r > 0.0;
      rho[3 * i] = off_axis ? rx / r : 0.0;
      rho[3 * i + 1] = off_axis ? ry / r : 0.0;
      rho[3 * i + 2] = off_axis ? rz / r : 0.0;
      const double t = r / (d_water + extra_water);
      const double start = nw * t / std::sqrt(1.0 + t * t), mid = 0.5 * (0.0 + hi_start);
      d_water_of[i] = d_water;
      r_of[i] = r;
      lo_of[i] = 0.0;
      hi_of[i] = front ? hi_start : 0.0;
      s_of[i] = front ? (mid < start ? mid : start) : 0.0;
      done_of[i] = front ? 0.0 : 1.0;
    }
  }
  const NewtonConstants c{d_air, tau, inv_na, inv_ng, inv_nw};
  int round = 0;
  auto lanes_from = [&](std::size_t i, std::size_t count) {
    return newtonRound(c, &l.d_water[i], &l.r[i], &l.s[i], &l.lo[i], &l.hi[i], &l.done[i], count);
  };
  for (std::size_t active = n; round < kMaxRounds && 8 * active > n; ++round)
    active = lanes_from(0, n);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = round; k < kMaxRounds && l.done[i] == 0.0; ++k) lanes_from(i, 1);
  const double* __restrict s_of = l.s.data();
  const double* __restrict hi_of = l.hi.data();
  const double* __restrict rho = l.rho.data();
  const double px = cx + (d_air + tau) * nx, py = cy + (d_air + tau) * ny,
               pz = cz + (d_air + tau) * nz;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = s_of[i];
    const double sin_air = s * inv_na, sin_glass = s * inv_ng;
    const double cos_air = std::sqrt(1.0 - sin_air * sin_air),
                 cos_glass = std::sqrt(1.0 - sin_glass * sin_glass);
    // Along N the path crosses d_air of air and tau of glass; sideways it moves by tan(phi)
    // in each.
    const double side = d_air * sin_air / cos_air + tau * sin_glass / cos_glass;
    const double rx = rho[3 * i], ry = rho[3 * i + 1], rz = rho[3 * i + 2];
    double* __restrict path = paths + 6 * i;
    path[0] = cos_air * nx + sin_air * rx;
    path[1] = cos_air * ny + sin_air * ry;
    path[2] = cos_air * nz + sin_air * rz;
    path[3] = px + side * rx;
    path[4] = py + side * ry;
    path[5] = pz + side * rz;
    ok[i] = hi_of[i] > 0.0;
  }
}

}  // namespace pipescan::sim::kernels
