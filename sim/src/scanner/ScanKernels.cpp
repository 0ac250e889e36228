#include "ScanKernels.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

// Every kernel below is built for AVX-512, AVX2 and the x86-64 baseline (VectorClones.hpp).
// This unit is built without contraction of a * b + c into a fused multiply-add
// (sim/CMakeLists.txt), so every clone gives the same bits as the scalar formulas they
// vectorise. The test suite builds this file once more for the baseline alone
// (PIPESCAN_SCAN_KERNELS_BASELINE, into namespace kernels::baseline) to check exactly that.
#ifdef PIPESCAN_SCAN_KERNELS_BASELINE
#define PIPESCAN_NO_VECTOR_CLONES 1
#endif
#include "pipescan/core/VectorClones.hpp"

namespace pipescan::sim::kernels {
#ifdef PIPESCAN_SCAN_KERNELS_BASELINE
namespace baseline {
#endif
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

struct PathStart {
  double nx, ny, nz, cx, cy, cz, d_air, tau, extra_water, nw, hi_start;
};

// Each water point's radius, unit radial direction, water depth and Newton start.
PIPESCAN_VECTOR_CLONES
void startLanes(PathStart c, const double* __restrict points, std::size_t n,
                double* __restrict d_water_of, double* __restrict r_of, double* __restrict s_of,
                double* __restrict lo_of, double* __restrict hi_of, double* __restrict done_of,
                double* __restrict rho) {
  const double nx = c.nx, ny = c.ny, nz = c.nz, cx = c.cx, cy = c.cy, cz = c.cz;
  const double d_air = c.d_air, tau = c.tau, extra_water = c.extra_water, nw = c.nw,
               hi_start = c.hi_start;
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

// A port as seen from one origin: what every ray from there through it needs.
struct Slab {
  double nx, ny, nz, tau, rg, rw, to_inner;
};

inline Slab slabFrom(const Port& port, double ox, double oy, double oz) {
  const double nx = port.normal[0], ny = port.normal[1], nz = port.normal[2];
  return {nx,
          ny,
          nz,
          port.tau_m,
          port.r_glass,
          port.r_water,
          (port.point[0] - ox) * nx + (port.point[1] - oy) * ny + (port.point[2] - oz) * nz};
}

// A rigid motion (R row-major, t) as plain numbers, applied with the sums in the order
// Eigen's Isometry3d * Vector3d and Matrix3d * Vector3d take them (the same bits as the scalar
// code the kernels replace).
struct Motion {
  double r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz;
};

inline Motion motionFrom(const double R[9], const double t[3]) {
  return {R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8], t[0], t[1], t[2]};
}

struct Vec3 {
  double x, y, z;
};

inline Vec3 movePoint(const Motion& m, double x, double y, double z) {
  return {m.r00 * x + m.r01 * y + m.r02 * z + m.tx, m.r10 * x + m.r11 * y + m.r12 * z + m.ty,
          m.r20 * x + m.r21 * y + m.r22 * z + m.tz};
}

inline Vec3 turnDirection(const Motion& m, double x, double y, double z) {
  return {m.r00 * x + m.r01 * y + m.r02 * z, m.r10 * x + m.r11 * y + m.r12 * z,
          m.r20 * x + (m.r21 * y + m.r22 * z)};
}

// A water ray (origin o, direction d), and whether there is one.
struct LaneRay {
  double ox, oy, oz, dx, dy, dz;
  bool ok;
};

// The water ray of the unit air direction d from (ox, oy, oz): none where the ray misses the
// port's side or is totally reflected. Both faces are parallel, so the tangential part of n d
// is the same in every medium (the Snell invariant): each medium's direction follows from it
// at once.
inline LaneRay traceLane(const Slab& p, double ox, double oy, double oz, double dx, double dy,
                         double dz) {
  const double along = dx * p.nx + dy * p.ny + dz * p.nz;
  const double tx = dx - along * p.nx, ty = dy - along * p.ny, tz = dz - along * p.nz;
  const double sin2_air = tx * tx + ty * ty + tz * tz;
  const double cos2_glass = 1.0 - p.rg * p.rg * sin2_air;
  const double cos2_water = 1.0 - p.rw * p.rw * sin2_air;
  const double a = p.to_inner / along, b = p.tau * p.rg / std::sqrt(cos2_glass);
  const double c = std::sqrt(cos2_water);
  return {ox + a * dx + p.tau * p.nx + b * tx,
          oy + a * dy + p.tau * p.ny + b * ty,
          oz + a * dz + p.tau * p.nz + b * tz,
          p.rw * tx + c * p.nx,
          p.rw * ty + c * p.ny,
          p.rw * tz + c * p.nz,
          bool((along > 0.0) & (cos2_glass >= 0.0) & (cos2_water >= 0.0))};
}

}  // namespace

PIPESCAN_VECTOR_CLONES
void tracePort(const Port& port, const double origin[3], const double* __restrict directions,
               std::size_t n, double* __restrict rays) {
  // (The constants are copied so that the loop reads nothing its stores could change, and
  // vectorises.)
  const double ox = origin[0], oy = origin[1], oz = origin[2];
  const Slab slab = slabFrom(port, ox, oy, oz);
  for (std::size_t i = 0; i < n; ++i) {
    const LaneRay ray = traceLane(slab, ox, oy, oz, directions[3 * i], directions[3 * i + 1],
                                  directions[3 * i + 2]);
    // Missing the port's side or totally reflected: a zero direction.
    rays[6 * i] = ray.ox;
    rays[6 * i + 1] = ray.oy;
    rays[6 * i + 2] = ray.oz;
    rays[6 * i + 3] = ray.ok ? ray.dx : 0.0;
    rays[6 * i + 4] = ray.ok ? ray.dy : 0.0;
    rays[6 * i + 5] = ray.ok ? ray.dz : 0.0;
  }
}

namespace {

// The fan's rays in double precision, as arrays (zero where totally reflected).
PIPESCAN_VECTOR_CLONES
void fanLanes(Slab slab, double ox, double oy, double oz, double cx, double cy, double cz,
              double ax, double ay, double az, Motion m, const double* __restrict weights,
              std::size_t n, double* __restrict rox, double* __restrict roy, double* __restrict roz,
              double* __restrict rdx, double* __restrict rdy, double* __restrict rdz) {
  for (std::size_t i = 0; i < n; ++i) {
    const double wc = weights[2 * i], wa = weights[2 * i + 1];
    const LaneRay ray =
        traceLane(slab, ox, oy, oz, wc * cx + wa * ax, wc * cy + wa * ay, wc * cz + wa * az);
    const Vec3 o = movePoint(m, ray.ox, ray.oy, ray.oz),
               d = turnDirection(m, ray.dx, ray.dy, ray.dz);
    rox[i] = ray.ok ? o.x : 0.0;
    roy[i] = ray.ok ? o.y : 0.0;
    roz[i] = ray.ok ? o.z : 0.0;
    rdx[i] = ray.ok ? d.x : 0.0;
    rdy[i] = ray.ok ? d.y : 0.0;
    rdz[i] = ray.ok ? d.z : 0.0;
  }
}

// Rounded to float and interleaved, as Embree takes them. (A pass of its own: in one loop with
// the doubles, the compiler's vectors follow the floats and run out of registers.)
PIPESCAN_VECTOR_CLONES
void toFloatTriples(const double* __restrict x, const double* __restrict y,
                    const double* __restrict z, std::size_t n, float* __restrict out) {
  for (std::size_t i = 0; i < n; ++i) {
    out[3 * i] = static_cast<float>(x[i]);
    out[3 * i + 1] = static_cast<float>(y[i]);
    out[3 * i + 2] = static_cast<float>(z[i]);
  }
}

}  // namespace

void laserFan(const Port& port, const double origin[3], const double central[3],
              const double axis[3], const double* weights, std::size_t n, const double R[9],
              const double t[3], float* origins, float* directions) {
  thread_local std::vector<double> work;
  work.resize(6 * n);
  double* w = work.data();
  fanLanes(slabFrom(port, origin[0], origin[1], origin[2]), origin[0], origin[1], origin[2],
           central[0], central[1], central[2], axis[0], axis[1], axis[2], motionFrom(R, t), weights,
           n, w, w + n, w + 2 * n, w + 3 * n, w + 4 * n, w + 5 * n);
  toFloatTriples(w, w + n, w + 2 * n, n, origins);
  toFloatTriples(w + 3 * n, w + 4 * n, w + 5 * n, n, directions);
}

namespace {

PIPESCAN_VECTOR_CLONES
void solvePaths(const Port& port, const double center[3], const double* __restrict points,
                std::size_t n, double* __restrict paths, double* __restrict ok) {
  // f(s) = d_air tan(asin(s/na)) + tau tan(asin(s/ng)) + d_w tan(asin(s/nw)) - r rises
  // monotonically on [0, s_max): safeguarded Newton, kept inside a bracket. All points take
  // their rounds together; the few left after the common ones finish on their own.
  const double nx = port.normal[0], ny = port.normal[1], nz = port.normal[2];
  const double cx = center[0], cy = center[1], cz = center[2];
  const double d_air = slabFrom(port, cx, cy, cz).to_inner;
  const double tau = port.tau_m;
  const double inv_na = port.inv_na, inv_ng = port.inv_ng, inv_nw = port.inv_nw;
  const double nw = port.n_water, hi_start = port.s_max * (1.0 - 1e-12);
  // Water holds nearly all of the path: the start solves as if it held all of it, with the
  // air and glass as extra water of the same paraxial effect; Newton then starts within 1e-4.
  const double extra_water = (d_air * inv_na + tau * inv_ng) * nw;
  thread_local Lanes l;
  l.resize(n);
  startLanes(PathStart{nx, ny, nz, cx, cy, cz, d_air, tau, extra_water, nw, hi_start}, points, n,
             l.d_water.data(), l.r.data(), l.s.data(), l.lo.data(), l.hi.data(), l.done.data(),
             l.rho.data());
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
    ok[i] = hi_of[i] > 0.0 ? 1.0 : 0.0;
  }
}

// Flags and codes computed as doubles, as bytes. (A loop of its own: in the loops that compute
// them among doubles, byte stores make the compiler's vectors follow the bytes, and at 64 lanes
// it gave up on the AVX-512 clone.)
PIPESCAN_VECTOR_CLONES
void toBytes(const double* __restrict codes, std::size_t n, std::uint8_t* __restrict out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(codes[i]);
}

// Scratch for a kernel's flags as doubles, kept per thread.
double* codeScratch(std::size_t n) {
  thread_local std::vector<double> codes;
  codes.resize(n);
  return codes.data();
}

}  // namespace

void pathsToCenter(const Port& port, const double center[3], const double* points, std::size_t n,
                   double* paths, std::uint8_t* ok) {
  double* codes = codeScratch(n);
  solvePaths(port, center, points, n, paths, codes);
  toBytes(codes, n, ok);
}

namespace {

// The pixel of each path's air direction, where it is on the image. Three loops: in one, the
// compiler found no vectors for the group of path loads (with the flags, or with the copies).
PIPESCAN_VECTOR_CLONES
void pixelLanes(Image image, const double* __restrict paths, const double* __restrict path_ok,
                std::size_t n, double* __restrict pixels, double* __restrict outer_points,
                double* __restrict ok) {
  // (The image's numbers copied, so that the loops read nothing their stores could change.)
  const double cx = image.cx, cy = image.cy, fx = image.fx, fy = image.fy;
  const double width = image.width, height = image.height;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = paths[6 * i], dy = paths[6 * i + 1], dz = paths[6 * i + 2];
    pixels[2 * i] = cx + fx * dx / dz;
    pixels[2 * i + 1] = cy + fy * dy / dz;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double u = pixels[2 * i], v = pixels[2 * i + 1];
    ok[i] = (path_ok[i] != 0.0) & (paths[6 * i + 2] > 1e-9) & !(u < 0) & !(v < 0) & !(u >= width) &
                    !(v >= height)
                ? 1.0
                : 0.0;
  }
  for (std::size_t i = 0; i < n; ++i) {
    outer_points[3 * i] = paths[6 * i + 3];
    outer_points[3 * i + 1] = paths[6 * i + 4];
    outer_points[3 * i + 2] = paths[6 * i + 5];
  }
}

}  // namespace

void project(const Port& port, const Image& image, const double* points, std::size_t n,
             double* pixels, double* outer_points, std::uint8_t* ok) {
  thread_local std::vector<double> paths, path_ok;
  paths.resize(6 * n);
  path_ok.resize(n);
  const double center[3] = {0.0, 0.0, 0.0};
  solvePaths(port, center, points, n, paths.data(), path_ok.data());
  double* codes = codeScratch(n);
  pixelLanes(image, paths.data(), path_ok.data(), n, pixels, outer_points, codes);
  toBytes(codes, n, ok);
}

namespace {

constexpr double kToleranceM = 1e-9;  // between the rays: far below float output
// A root this close (in tangent squared) to the traced rays lies on their linear interpolation
// (a secant root between two rays: the product of its distances to them; a Newton root on the
// start ray's tangent line: the step squared) to within half this span times the rays'
// curvature (at most about 1.5 per unit tangent squared): below 0.75 nm at 10 m, inside the
// search's own 1 nm, so no further ray is traced.
constexpr double kInterpolationSpan = 1e-10;
constexpr int kMaxSecantRounds = 30;

// Rays as six arrays, one per coordinate (structure of arrays: each loop below then reads and
// writes whole vectors without shuffles).
struct Rays {
  double *ox, *oy, *oz, *dx, *dy, *dz;
};

// The search of each pixel (a Newton step, then secant steps), as arrays carved from one
// buffer: one entry per pixel.
struct Search {
  std::vector<double> buffer;
  double *a0, *f0, *df0, *a1, *f1, *ok, *active, *cand_f, *traced;
  Rays camera, laser0, dlaser0, laser, cand;
  void resize(std::size_t n) {
    buffer.resize(39 * n);
    double* p = buffer.data();
    for (double** a : {&a0, &f0, &df0, &a1, &f1, &ok, &active, &cand_f, &traced}) {
      *a = p;
      p += n;
    }
    for (Rays* r : {&camera, &laser0, &dlaser0, &laser, &cand})
      for (double** a : {&r->ox, &r->oy, &r->oz, &r->dx, &r->dy, &r->dz}) {
        *a = p;
        p += n;
      }
  }
};

inline void putRay(Rays r, std::size_t i, double ox, double oy, double oz, double dx, double dy,
                   double dz) {
  r.ox[i] = ox;
  r.oy[i] = oy;
  r.oz[i] = oz;
  r.dx[i] = dx;
  r.dy[i] = dy;
  r.dz[i] = dz;
}

// The line's fan: central direction, fan axis and the mirror (where the rays start), as plain
// numbers so that a loop over lanes holds them in registers.
struct Fan {
  double cx, cy, cz, ax, ay, az, mx, my, mz;
};

// In the loops below every lane reads and writes only its own entries, which the compiler
// cannot prove of arrays carved from one buffer: `ivdep` tells it so, and the loops vectorise.

// The laser ray at tangent a_of[i] of each lane in [begin, end) and the signed distance
// between it and the lane's camera ray (zero where the camera ray meets the sheet), written as
// candidates (traced = 0 where the ray does not leave the port) for commitLanes.
PIPESCAN_VECTOR_CLONES
void evaluateLanes(Slab slab, Fan fan, const double* a_of, Rays camera, double* f_of, Rays cand,
                   double* traced, std::size_t begin, std::size_t end) {
#pragma GCC ivdep
  for (std::size_t i = begin; i < end; ++i) {
    const double a = a_of[i];
    // fanDirection: normalised, as the axis need not be square to the central direction.
    double vx = fan.cx + a * fan.ax, vy = fan.cy + a * fan.ay, vz = fan.cz + a * fan.az;
    const double z = std::sqrt(vx * vx + vy * vy + vz * vz);
    const bool nonzero = z > 0.0;
    vx = nonzero ? vx / z : vx;
    vy = nonzero ? vy / z : vy;
    vz = nonzero ? vz / z : vz;
    const LaneRay ray = traceLane(slab, fan.mx, fan.my, fan.mz, vx, vy, vz);
    const double cdx = camera.dx[i], cdy = camera.dy[i], cdz = camera.dz[i];
    const double mx = cdy * ray.dz - cdz * ray.dy, my = cdz * ray.dx - cdx * ray.dz,
                 mz = cdx * ray.dy - cdy * ray.dx;
    f_of[i] = ((ray.ox - camera.ox[i]) * mx + (ray.oy - camera.oy[i]) * my +
               (ray.oz - camera.oz[i]) * mz) /
              std::sqrt(mx * mx + my * my + mz * mz);
    putRay(cand, i, ray.ox, ray.oy, ray.oz, ray.dx, ray.dy, ray.dz);
    traced[i] = ray.ok ? 1.0 : 0.0;
  }
}

// The laser ray at tangent a0 of every lane, the signed distance f between it and the lane's
// camera ray as in evaluateLanes, and both their derivatives in the tangent (forward mode
// through the normalisation, both refractions and the distance): one ray gives a Newton step.
PIPESCAN_VECTOR_CLONES
void tangentLanes(Slab p, Fan fan, const double* a_of, Rays camera, double* f_of, double* df_of,
                  Rays ray_of, Rays dray_of, double* traced, std::size_t n) {
#pragma GCC ivdep
  for (std::size_t i = 0; i < n; ++i) {
    const double a = a_of[i];
    // The unit fan direction u and du/da = (axis - u (u . axis)) / |v|.
    const double vx = fan.cx + a * fan.ax, vy = fan.cy + a * fan.ay, vz = fan.cz + a * fan.az;
    const double inv_z = 1.0 / std::sqrt(vx * vx + vy * vy + vz * vz);
    const double ux = vx * inv_z, uy = vy * inv_z, uz = vz * inv_z;
    const double u_axis = ux * fan.ax + uy * fan.ay + uz * fan.az;
    const double dux = (fan.ax - u_axis * ux) * inv_z, duy = (fan.ay - u_axis * uy) * inv_z,
                 duz = (fan.az - u_axis * uz) * inv_z;
    // traceLane and its derivative: the tangential part t, the path to the inner face (A), the
    // sideways shift in the glass (B) and the water direction's normal part (C).
    const double along = ux * p.nx + uy * p.ny + uz * p.nz;
    const double d_along = dux * p.nx + duy * p.ny + duz * p.nz;
    const double tx = ux - along * p.nx, ty = uy - along * p.ny, tz = uz - along * p.nz;
    const double dtx = dux - d_along * p.nx, dty = duy - d_along * p.ny, dtz = duz - d_along * p.nz;
    const double sin2 = tx * tx + ty * ty + tz * tz;
    const double d_sin2 = 2.0 * (tx * dtx + ty * dty + tz * dtz);
    const double cos2_glass = 1.0 - p.rg * p.rg * sin2, cos2_water = 1.0 - p.rw * p.rw * sin2;
    const double inv_along = 1.0 / along;
    const double A = p.to_inner * inv_along, dA = -A * d_along * inv_along;
    const double inv_glass = 1.0 / std::sqrt(cos2_glass);
    const double B = p.tau * p.rg * inv_glass;
    const double dB = 0.5 * B * p.rg * p.rg * d_sin2 * inv_glass * inv_glass;
    const double C = std::sqrt(cos2_water), dC = -0.5 * p.rw * p.rw * d_sin2 / C;
    const double ox = fan.mx + A * ux + p.tau * p.nx + B * tx,
                 oy = fan.my + A * uy + p.tau * p.ny + B * ty,
                 oz = fan.mz + A * uz + p.tau * p.nz + B * tz;
    const double dox = dA * ux + A * dux + dB * tx + B * dtx,
                 doy = dA * uy + A * duy + dB * ty + B * dty,
                 doz = dA * uz + A * duz + dB * tz + B * dtz;
    const double dx = p.rw * tx + C * p.nx, dy = p.rw * ty + C * p.ny, dz = p.rw * tz + C * p.nz;
    const double ddx = p.rw * dtx + dC * p.nx, ddy = p.rw * dty + dC * p.ny,
                 ddz = p.rw * dtz + dC * p.nz;
    // f = w . m / |m| with w from the camera ray's origin, m = (camera direction) x d.
    const double cdx = camera.dx[i], cdy = camera.dy[i], cdz = camera.dz[i];
    const double wx = ox - camera.ox[i], wy = oy - camera.oy[i], wz = oz - camera.oz[i];
    const double mx = cdy * dz - cdz * dy, my = cdz * dx - cdx * dz, mz = cdx * dy - cdy * dx;
    const double dmx = cdy * ddz - cdz * ddy, dmy = cdz * ddx - cdx * ddz,
                 dmz = cdx * ddy - cdy * ddx;
    const double inv_m = 1.0 / std::sqrt(mx * mx + my * my + mz * mz);
    const double f = (wx * mx + wy * my + wz * mz) * inv_m;
    const double m_dm = (mx * dmx + my * dmy + mz * dmz) * inv_m;
    f_of[i] = f;
    df_of[i] = (dox * mx + doy * my + doz * mz + wx * dmx + wy * dmy + wz * dmz) * inv_m -
               f * m_dm * inv_m;
    putRay(ray_of, i, ox, oy, oz, dx, dy, dz);
    putRay(dray_of, i, dox, doy, doz, ddx, ddy, ddz);
    traced[i] = (along > 0.0) & (cos2_glass >= 0.0) & (cos2_water >= 0.0) ? 1.0 : 0.0;
  }
}

// The Newton step from each active lane's start: where it is short enough, the end of the
// search, with the ray at the root on the start ray's tangent line (its distance from the true
// ray is half the step squared times the rays' curvature: within the search's tolerance, as
// for an interpolated secant root, see kInterpolationSpan). Elsewhere the search goes on from
// the start and the Newton root (or the start plus 1e-6 where the slope is of no use); a lost
// start ray ends it.
PIPESCAN_VECTOR_CLONES
void newtonLanes(const double* a0, const double* f0, const double* df0, const double* traced,
                 Rays ray0, Rays dray0, double* ok, double* active, double* a1, double* f1,
                 Rays ray, std::size_t n) {
#pragma GCC ivdep
  for (std::size_t i = 0; i < n; ++i) {
    const double A0 = a0[i], F0 = f0[i], step = -F0 / df0[i];
    const bool on = active[i] != 0.0, lost = traced[i] == 0.0;
    const bool usable = std::abs(step) < 1.0;  // also not NaN
    const bool converged = std::abs(F0) < kToleranceM;
    const bool close = usable & (step * step < kInterpolationSpan);
    const double h = converged ? 0.0 : step;
    const bool finish = on & !lost & (converged | close);
    ray.ox[i] = ray0.ox[i] + h * dray0.ox[i];
    ray.oy[i] = ray0.oy[i] + h * dray0.oy[i];
    ray.oz[i] = ray0.oz[i] + h * dray0.oz[i];
    ray.dx[i] = ray0.dx[i] + h * dray0.dx[i];
    ray.dy[i] = ray0.dy[i] + h * dray0.dy[i];
    ray.dz[i] = ray0.dz[i] + h * dray0.dz[i];
    a1[i] = finish ? A0 + h : (usable ? A0 + step : A0 + 1e-6);
    f1[i] = finish ? (converged ? F0 : 0.0) : F0;
    ok[i] = on & lost ? 0.0 : ok[i];
    active[i] = on & !lost & !finish ? 1.0 : 0.0;
  }
}

// Takes the candidates of evaluateLanes into the active lanes' distance and ray; a lost ray
// ends the lane's search (ok = 0) and leaves its last values.
PIPESCAN_VECTOR_CLONES
void commitLanes(const double* cand_f, Rays cand, const double* traced, const double* active,
                 double* ok, double* f, Rays ray, std::size_t begin, std::size_t end) {
#pragma GCC ivdep
  for (std::size_t i = begin; i < end; ++i) {
    const bool on = active[i] != 0.0, hit = traced[i] != 0.0;
    const bool take = on & hit;
    ok[i] = on & !hit ? 0.0 : ok[i];
    f[i] = take ? cand_f[i] : f[i];
    ray.ox[i] = take ? cand.ox[i] : ray.ox[i];
    ray.oy[i] = take ? cand.oy[i] : ray.oy[i];
    ray.oz[i] = take ? cand.oz[i] : ray.oz[i];
    ray.dx[i] = take ? cand.dx[i] : ray.dx[i];
    ray.dy[i] = take ? cand.dy[i] : ray.dy[i];
    ray.dz[i] = take ? cand.dz[i] : ray.dz[i];
  }
}

// One secant round of the lanes in [begin, end): a step to the secant root, or the end of the
// search (converged, lost, or the root next to the two traced rays).
PIPESCAN_VECTOR_CLONES
void secantLanes(double* a0, double* f0, double* a1, double* f1, const double* ok, double* active,
                 Rays laser0, Rays laser, std::size_t begin, std::size_t end) {
#pragma GCC ivdep
  for (std::size_t i = begin; i < end; ++i) {
    const double A0 = a0[i], F0 = f0[i], A1 = a1[i], F1 = f1[i];
    const bool on = active[i] != 0.0;
    const bool stop = (ok[i] == 0.0) | (std::abs(F1) < kToleranceM) | (F1 == F0);
    const double a2 = A1 - F1 * (A1 - A0) / (F1 - F0);
    const bool close = std::abs((a2 - A0) * (a2 - A1)) < kInterpolationSpan;
    const bool interpolate = on & !stop & close, step = on & !stop & !close;
    const double t = (a2 - A0) / (A1 - A0);
    // The interpolated ray, or (a secant step) the current ray becomes the previous one.
    auto advance = [&](double* prev, double* cur) {
      const double p = prev[i], c = cur[i];
      cur[i] = interpolate ? p + t * (c - p) : c;
      prev[i] = step ? c : p;
    };
    advance(laser0.ox, laser.ox);
    advance(laser0.oy, laser.oy);
    advance(laser0.oz, laser.oz);
    advance(laser0.dx, laser.dx);
    advance(laser0.dy, laser.dy);
    advance(laser0.dz, laser.dz);
    a0[i] = step ? A1 : A0;
    f0[i] = step ? F1 : F0;
    a1[i] = interpolate | step ? a2 : A1;
    f1[i] = interpolate ? 0.0 : F1;
    active[i] = step ? 1.0 : 0.0;
  }
}

// The camera ray of each pixel (ScannerGeometry::cameraRay: unit in air, then through the
// port; all zero where there is none) and the search's start.
PIPESCAN_VECTOR_CLONES
void cameraLanes(Slab slab, Image camera, const double* pixels, const double* starts, Rays ray,
                 double* ok, double* active, double* a0, double* a1, std::size_t n) {
#pragma GCC ivdep
  for (std::size_t i = 0; i < n; ++i) {
    const double x = (pixels[2 * i] - camera.cx) / camera.fx,
                 y = (pixels[2 * i + 1] - camera.cy) / camera.fy, z = 1.0;
    const double norm = std::sqrt(x * x + y * y + z * z);
    const LaneRay r = traceLane(slab, 0.0, 0.0, 0.0, x / norm, y / norm, z / norm);
    ray.ox[i] = r.ok ? r.ox : 0.0;
    ray.oy[i] = r.ok ? r.oy : 0.0;
    ray.oz[i] = r.ok ? r.oz : 0.0;
    ray.dx[i] = r.ok ? r.dx : 0.0;
    ray.dy[i] = r.ok ? r.dy : 0.0;
    ray.dz[i] = r.ok ? r.dz : 0.0;
    ok[i] = r.ok ? 1.0 : 0.0;
    active[i] = r.ok ? 1.0 : 0.0;
    a0[i] = starts[i];
    a1[i] = starts[i] + 1e-6;
  }
}

PIPESCAN_VECTOR_CLONES
std::size_t countActive(const double* active, std::size_t n) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) count += active[i] != 0.0;
  return count;
}

// Where the rays come closest: their midpoint, unless behind either origin (a spurious root of
// the distance, not a triangulated point), beyond the fan, or not converged.
PIPESCAN_VECTOR_CLONES
void midpointLanes(Rays cam, Rays laser, const double* ok, const double* f1, const double* a1,
                   double max_tan, std::size_t n, double* points, double* status) {
#pragma GCC ivdep
  for (std::size_t i = 0; i < n; ++i) {
    const double aox = cam.ox[i], aoy = cam.oy[i], aoz = cam.oz[i];
    const double adx = cam.dx[i], ady = cam.dy[i], adz = cam.dz[i];
    const double box = laser.ox[i], boy = laser.oy[i], boz = laser.oz[i];
    const double bdx = laser.dx[i], bdy = laser.dy[i], bdz = laser.dz[i];
    const double wx = aox - box, wy = aoy - boy, wz = aoz - boz;
    const double A = adx * adx + ady * ady + adz * adz, B = adx * bdx + ady * bdy + adz * bdz,
                 C = bdx * bdx + bdy * bdy + bdz * bdz, D = adx * wx + ady * wy + adz * wz,
                 E = bdx * wx + bdy * wy + bdz * wz;
    const double denom = A * C - B * B;
    const double s = (B * E - C * D) / denom, t = (A * E - B * D) / denom;
    points[3 * i] = 0.5 * (aox + s * adx + box + t * bdx);
    points[3 * i + 1] = 0.5 * (aoy + s * ady + boy + t * bdy);
    points[3 * i + 2] = 0.5 * (aoz + s * adz + boz + t * bdz);
    const bool found = (ok[i] != 0.0) & (std::abs(f1[i]) < 1e-6) & (std::abs(a1[i]) <= max_tan) &
                       (denom > 1e-15) & !(s <= 0.0) & !(t <= 0.0);
    const bool has_camera = (adx != 0.0) | (ady != 0.0) | (adz != 0.0);
    status[i] = found ? kPoint : has_camera ? kNoPoint : kNoCameraRay;  // as doubles
  }
}

}  // namespace

void reconstructExact(const Port& camera_port, const Port& laser_port, const Image& camera,
                      const Sheet& sheet, const double* pixels, const double* starts, std::size_t n,
                      double* points, std::uint8_t* status) {
  thread_local Search w;
  w.resize(n);
  const Slab laser_slab = slabFrom(laser_port, sheet.mirror[0], sheet.mirror[1], sheet.mirror[2]);
  const Fan fan{sheet.central[0], sheet.central[1], sheet.central[2], sheet.axis[0],  sheet.axis[1],
                sheet.axis[2],    sheet.mirror[0],  sheet.mirror[1],  sheet.mirror[2]};
  cameraLanes(slabFrom(camera_port, 0.0, 0.0, 0.0), camera, pixels, starts, w.camera, w.ok,
              w.active, w.a0, w.a1, n);
  auto evaluate = [&](const double* a, double* f, Rays ray, std::size_t begin, std::size_t end) {
    evaluateLanes(laser_slab, fan, a, w.camera, w.cand_f, w.cand, w.traced, begin, end);
    commitLanes(w.cand_f, w.cand, w.traced, w.active, w.ok, f, ray, begin, end);
  };
  auto secant = [&](std::size_t begin, std::size_t end) {
    secantLanes(w.a0, w.f0, w.a1, w.f1, w.ok, w.active, w.laser0, w.laser, begin, end);
  };
  // A Newton step from the start ends nearly every search (the start is the fan angle of the
  // light that made the peak, within about 1e-5 of the root).
  tangentLanes(laser_slab, fan, w.a0, w.camera, w.f0, w.df0, w.laser0, w.dlaser0, w.traced, n);
  newtonLanes(w.a0, w.f0, w.df0, w.traced, w.laser0, w.dlaser0, w.ok, w.active, w.a1, w.f1, w.laser,
              n);
  // The rest by secant steps from the start and the Newton root: a round is a ray, then a step.
  // Every lane takes the rounds together while many search (so that the rays of different
  // pixels overlap in the processor), then each finishes on its own.
  int round = 0;
  while (round < kMaxSecantRounds && 8 * countActive(w.active, n) > n) {
    evaluate(w.a1, w.f1, w.laser, 0, n);
    secant(0, n);
    ++round;
  }
  for (std::size_t i = 0; i < n; ++i)
    for (int k = round; k < kMaxSecantRounds && w.active[i] != 0.0; ++k) {
      evaluate(w.a1, w.f1, w.laser, i, i + 1);
      secant(i, i + 1);
    }
  double* codes = codeScratch(n);
  midpointLanes(w.camera, w.laser, w.ok, w.f1, w.a1, sheet.max_tan, n, points, codes);
  toBytes(codes, n, status);
}

namespace {

// e^x: x = k ln2 + r with |r| <= ln2 / 2 (Cody and Waite's two-part ln 2, as in fdlibm), e^r by
// its Taylor series to degree 13 (truncation below 1e-17), and 2^k put into the exponent bits.
// Only elementwise IEEE operations and integer bit work: a loop over it vectorises, and every
// processor gives the same bits. x is clamped to [-708, 709] (beyond: under- and overflow).
inline double expLane(double x) {
  constexpr double kLog2e = 1.4426950408889634;
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  x = x < -708.0 ? -708.0 : (x > 709.0 ? 709.0 : x);
  const double shifted = x * kLog2e + kShift;  // k in its low mantissa bits
  const double k = shifted - kShift;
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  constexpr double c[] = {1.0 / 6227020800.0,
                          1.0 / 479001600.0,
                          1.0 / 39916800.0,
                          1.0 / 3628800.0,
                          1.0 / 362880.0,
                          1.0 / 40320.0,
                          1.0 / 5040.0,
                          1.0 / 720.0,
                          1.0 / 120.0,
                          1.0 / 24.0,
                          1.0 / 6.0,
                          0.5,
                          1.0,
                          1.0};
  double p = c[0];
  for (int i = 1; i < 14; ++i) p = p * r + c[i];
  std::uint64_t bits, shift_bits;
  std::memcpy(&bits, &shifted, sizeof bits);
  std::memcpy(&shift_bits, &kShift, sizeof shift_bits);
  const std::uint64_t scale_bits = (bits - shift_bits + 1023u) << 52;  // 2^k
  double scale;
  std::memcpy(&scale, &scale_bits, sizeof scale);
  return p * scale;
}

PIPESCAN_VECTOR_CLONES
void exponentialLanes(const double* __restrict x, std::size_t n, double* __restrict out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = expLane(x[i]);
}

// What each ray struck, looked up per ray: the struck surface's albedo and its normal turned
// into the fan's frame, as arrays (zero where nothing was hit). A gather by surface, left
// scalar: vectorised (the index masked, the table as planes) it was slower on this project's
// processors, whose gathers are slow. returnLanes then reads plain arrays.
void surfaceLanes(const unsigned* __restrict surface, const float* __restrict ng_x,
                  const float* __restrict ng_y, const float* __restrict ng_z,
                  const double* __restrict rotation, const double* __restrict albedo,
                  std::size_t surfaces, std::size_t n, double* __restrict normals,
                  double* __restrict albedo_of) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t s = surface[i];
    if (s >= surfaces) {
      normals[3 * i] = normals[3 * i + 1] = normals[3 * i + 2] = 0.0;
      albedo_of[i] = 0.0;
      continue;
    }
    const double* r = rotation + 9 * s;
    const Motion turn{r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], 0.0, 0.0, 0.0};
    const Vec3 normal = turnDirection(turn, ng_x[i], ng_y[i], ng_z[i]);
    normals[3 * i] = normal.x;
    normals[3 * i + 1] = normal.y;
    normals[3 * i + 2] = normal.z;
    albedo_of[i] = albedo[s];
  }
}

PIPESCAN_VECTOR_CLONES
void returnLanes(const float* __restrict origins, const float* __restrict directions,
                 const float* __restrict range, const unsigned* __restrict surface,
                 const double* __restrict normals, const double* __restrict albedo,
                 std::size_t surfaces, double attenuation_per_m, std::size_t n,
                 const double* __restrict R, const double* __restrict t,
                 double* __restrict intensity, double* __restrict points,
                 double* __restrict moved) {
  const Motion m = motionFrom(R, t);
  const double two_c = 2.0 * attenuation_per_m;
  const double no_hit = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    const double range_i = range[i];
    const double R_m = surface[i] < surfaces ? range_i : no_hit;
    const double dx = directions[3 * i], dy = directions[3 * i + 1], dz = directions[3 * i + 2];
    const double nx = normals[3 * i], ny = normals[3 * i + 1], nz = normals[3 * i + 2];
    // Only the normal's angle to the ray counts, so its length joins the one division.
    intensity[i] = albedo[i] * std::abs(nx * dx + ny * dy + nz * dz) * expLane(-two_c * R_m) /
                   (std::sqrt(nx * nx + ny * ny + nz * nz) * R_m * R_m);
    const double x = origins[3 * i] + R_m * dx, y = origins[3 * i + 1] + R_m * dy,
                 z = origins[3 * i + 2] + R_m * dz;
    points[3 * i] = x;
    points[3 * i + 1] = y;
    points[3 * i + 2] = z;
    const Vec3 q = movePoint(m, x, y, z);
    moved[3 * i] = q.x;
    moved[3 * i + 1] = q.y;
    moved[3 * i + 2] = q.z;
  }
}

}  // namespace

void exponential(const double* x, std::size_t n, double* out) {
  exponentialLanes(x, n, out);
}

void fanReturns(const float* origins, const float* directions, const FanHits& hits,
                const Surfaces& surfaces, double attenuation_per_m, std::size_t n,
                const double R_move[9], const double t_move[3], double* intensity, double* points,
                double* moved_points) {
  thread_local std::vector<double> normals, albedo;
  normals.resize(3 * n);
  albedo.resize(n);
  surfaceLanes(hits.surface, hits.ng_x, hits.ng_y, hits.ng_z, surfaces.rotation, surfaces.albedo,
               surfaces.count, n, normals.data(), albedo.data());
  returnLanes(origins, directions, hits.range, hits.surface, normals.data(), albedo.data(),
              surfaces.count, attenuation_per_m, n, R_move, t_move, intensity, points,
              moved_points);
}

PIPESCAN_VECTOR_CLONES
void peakSpans(const double* __restrict pixels, const double* __restrict points, std::size_t n,
               int rows, double max_row_gap_px, double max_point_gap_m, double* __restrict span_ok,
               double* __restrict row_begin, double* __restrict row_end) {
  const double last_row = rows;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double va = pixels[2 * k + 1], vb = pixels[2 * k + 3];
    const double dv = vb - va;
    const double dx = points[3 * k + 3] - points[3 * k], dy = points[3 * k + 4] - points[3 * k + 1],
                 dz = points[3 * k + 5] - points[3 * k + 2];
    const double gap = std::sqrt(dx * dx + dy * dy + dz * dz);
    span_ok[k] =
        !(std::abs(dv) > max_row_gap_px) & !(std::abs(dv) < 1e-12) & !(gap > max_point_gap_m) ? 1.0
                                                                                              : 0.0;
    // row + 0.5 < v_hi is row < v_hi - 0.5 exactly (v is at least 0 on the image).
    const double lo = std::ceil((va < vb ? va : vb) - 0.5),
                 hi = std::ceil((va < vb ? vb : va) - 0.5);
    row_begin[k] = lo < 0.0 ? 0.0 : lo;
    row_end[k] = hi > last_row ? last_row : hi;
  }
}

PIPESCAN_VECTOR_CLONES
void visibilityRays(const double* __restrict spots, const double* __restrict outer_points,
                    std::size_t n, const double R[9], const double t[3],
                    double* __restrict directions, double* __restrict lengths) {
  const Motion m = motionFrom(R, t);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 port =
        movePoint(m, outer_points[3 * i], outer_points[3 * i + 1], outer_points[3 * i + 2]);
    const double x = port.x - spots[3 * i], y = port.y - spots[3 * i + 1],
                 z = port.z - spots[3 * i + 2];
    const double length = std::sqrt(x * x + y * y + z * z);
    directions[3 * i] = x / length;
    directions[3 * i + 1] = y / length;
    directions[3 * i + 2] = z / length;
    lengths[i] = length;
  }
}

PIPESCAN_VECTOR_CLONES
void stripeWidths(const double* __restrict normals, const double* __restrict views,
                  const double* __restrict intensity, std::size_t n, const double sheet_normal[3],
                  double stripe_sigma_px, double thickness_m, double px_per_m_at_1m,
                  double* __restrict sigma, double* __restrict amplitude) {
  const double sx = sheet_normal[0], sy = sheet_normal[1], sz = sheet_normal[2];
  const double s0 = stripe_sigma_px, quarter = 0.25 * thickness_m;
  for (std::size_t i = 0; i < n; ++i) {
    const double nx = normals[3 * i], ny = normals[3 * i + 1], nz = normals[3 * i + 2];
    const double inv_n = 1.0 / std::sqrt(nx * nx + ny * ny + nz * nz);
    double c = (sx * nx + sy * ny + sz * nz) * inv_n;
    c = c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c);
    // The band across d = s - c n (|d| = sin gamma for a unit s), seen from the camera.
    const double sin_raw = std::sqrt(1.0 - c * c);
    const double sin_gamma = sin_raw > 0.05 ? sin_raw : 0.05;
    const double vx = views[3 * i], vy = views[3 * i + 1], vz = views[3 * i + 2];
    const double dist = std::sqrt(vx * vx + vy * vy + vz * vz);
    const double sv = (sx * vx + sy * vy + sz * vz) / dist,
                 nv = (nx * vx + ny * vy + nz * vz) * inv_n / dist;
    const double dv = (sv - c * nv) / (sin_raw > 1e-12 ? sin_raw : 1.0);
    const double along2 = 1.0 - dv * dv;
    const double across = sin_raw > 1e-12 ? std::sqrt(along2 > 0.0 ? along2 : 0.0) : 1.0;
    const double band = quarter / sin_gamma * across * px_per_m_at_1m / dist;
    const double s = std::sqrt(s0 * s0 + band * band);
    sigma[i] = s;
    amplitude[i] = intensity[i] * s0 / s;
  }
}

PIPESCAN_VECTOR_CLONES
void undistort(const double k[4], const double* __restrict distorted, std::size_t n,
               double* __restrict points, double* __restrict ok) {
  const double k1 = k[0], k2 = k[1], p1 = k[2], p2 = k[3];
  for (std::size_t i = 0; i < n; ++i) {
    const double xd = distorted[2 * i], yd = distorted[2 * i + 1];
    double x = xd, y = yd;
    double fine = 1.0;
#pragma GCC unroll 5
    for (int step = 0; step < 5; ++step) {
      const double r2 = x * x + y * y;
      const double radial = 1.0 + r2 * (k1 + r2 * k2), dr = 2.0 * k1 + 4.0 * k2 * r2;
      const double xy = x * y;
      const double fx = x * radial + 2.0 * p1 * xy + p2 * (r2 + 2.0 * x * x) - xd;
      const double fy = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * xy - yd;
      const double a = radial + x * dr * x + 2.0 * p1 * y + 6.0 * p2 * x;
      const double b = x * dr * y + 2.0 * p1 * x + 2.0 * p2 * y;
      const double c = y * dr * x + 2.0 * p1 * x + 2.0 * p2 * y;
      const double d = radial + y * dr * y + 6.0 * p1 * y + 2.0 * p2 * x;
      const double det = a * d - b * c;
      fine = det > 0.0 ? fine : 0.0;
      const double inv = 1.0 / (det > 0.0 ? det : 1.0);
      x -= (d * fx - b * fy) * inv;
      y -= (a * fy - c * fx) * inv;
    }
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * k2);
    const double ex = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x) - xd;
    const double ey = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y - yd;
    points[2 * i] = x;
    points[2 * i + 1] = y;
    ok[i] = ex * ex + ey * ey < 1e-24 ? fine : 0.0;
  }
}

#ifdef PIPESCAN_SCAN_KERNELS_BASELINE
}  // namespace baseline
#endif
}  // namespace pipescan::sim::kernels
