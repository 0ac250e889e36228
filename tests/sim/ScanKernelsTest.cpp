#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "ScanKernelsBaseline.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/sim/scanner/Refraction.hpp"
#include "pipescan/sim/scanner/ScannerModel.hpp"
#include "pipescan/sim/scanner/ScannerProfile.hpp"

namespace pipescan::test {
namespace {

namespace kernels = sim::kernels;

// Bit for bit, whatever the values (NaN included).
template <class T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// Inputs where every kernel meets its special cases: rays away from the port and totally
// reflected, points behind the port, pixels off the sheet, hits and misses. 1003 of each, so
// that the vector loops' remainders run too.
struct Inputs {
  sim::ScannerProfile profile;
  kernels::Port camera = sim::PortOptics(profile.camera_port).kernelPort();
  kernels::Port laser = sim::PortOptics(profile.laser_port).kernelPort();
  std::vector<double> directions, weights, points, pixels, starts, x;
  std::vector<float> origins_f, directions_f, range_f, ng_x, ng_y, ng_z;
  std::vector<unsigned> surface;  // one in ten past the table: a miss
  // Three surfaces: the world's frame and two turned ones.
  std::vector<double> rotation = {1,    0,    0,    0,    1,   0,   0,    0,    1,
                                  0.36, 0.48, -0.8, -0.8, 0.6, 0.0, 0.48, 0.64, 0.6,
                                  0.0,  -1.0, 0.0,  1.0,  0.0, 0.0, 0.0,  0.0,  1.0};
  std::vector<double> albedo = {0.2, 0.5, 0.9};
  static constexpr std::size_t n = 1003;

  Inputs() {
    core::Rng rng(17);
    for (std::size_t i = 0; i < n; ++i) {
      const double d[3] = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.3, 1)};
      const double norm = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      for (const double c : d) directions.push_back(c / norm);
      weights.push_back(rng.uniform(0.8, 1.0));
      weights.push_back(rng.uniform(-0.6, 0.6));
      for (const double c : {rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-0.2, 4.0)})
        points.push_back(c);
      pixels.push_back(rng.uniform(-10, profile.width_px + 10.0));
      pixels.push_back(rng.uniform(0, profile.height_px));
      starts.push_back(rng.uniform(-0.5, 0.5));
      ng_x.push_back(static_cast<float>(rng.normal()));
      ng_y.push_back(static_cast<float>(rng.normal()));
      ng_z.push_back(static_cast<float>(rng.normal()));
      surface.push_back(rng.uniform() < 0.1 ? 0xFFFFFFFFu : static_cast<unsigned>(rng.below(3)));
      range_f.push_back(static_cast<float>(rng.uniform(0.5, 8.0)));
      for (int k = 0; k < 3; ++k) {
        origins_f.push_back(static_cast<float>(rng.uniform(-1, 1)));
        directions_f.push_back(static_cast<float>(directions[3 * i + k]));
      }
      x.push_back(rng.uniform(-720, 720));
    }
  }
};

// The kernels this machine runs (AVX-512 or AVX2 where there is one) give the bits of the
// baseline build: no fused multiply-adds, no reassociation, the same IEEE operations.
TEST(ScanKernels, EveryCloneGivesTheBaselineBits) {
  const Inputs in;
  const std::size_t n = Inputs::n;
  const double origin[3] = {0.3, 0.0, 0.0}, zero[3] = {0, 0, 0};
  const double central[3] = {-0.2, 0.1, 0.97}, axis[3] = {0.0, 1.0, 0.0};
  const double R[9] = {0.36, 0.48, -0.8, -0.8, 0.6, 0.0, 0.48, 0.64, 0.6}, t[3] = {1, -2, 3};

  std::vector<double> rays(6 * n), rays_b(6 * n);
  kernels::tracePort(in.laser, origin, in.directions.data(), n, rays.data());
  kernels::baseline::tracePort(in.laser, origin, in.directions.data(), n, rays_b.data());
  EXPECT_TRUE(sameBits(rays, rays_b));

  std::vector<float> fo(3 * n), fd(3 * n), fo_b(3 * n), fd_b(3 * n);
  kernels::laserFan(in.laser, origin, central, axis, in.weights.data(), n, R, t, fo.data(),
                    fd.data());
  kernels::baseline::laserFan(in.laser, origin, central, axis, in.weights.data(), n, R, t,
                              fo_b.data(), fd_b.data());
  EXPECT_TRUE(sameBits(fo, fo_b));
  EXPECT_TRUE(sameBits(fd, fd_b));

  std::vector<double> paths(6 * n), paths_b(6 * n);
  std::vector<std::uint8_t> ok(n), ok_b(n);
  kernels::pathsToCenter(in.camera, zero, in.points.data(), n, paths.data(), ok.data());
  kernels::baseline::pathsToCenter(in.camera, zero, in.points.data(), n, paths_b.data(),
                                   ok_b.data());
  EXPECT_TRUE(sameBits(ok, ok_b));
  for (std::size_t i = 0; i < n; ++i) {  // where there is no path the values are unspecified
    if (ok[i]) {
      EXPECT_EQ(std::memcmp(&paths[6 * i], &paths_b[6 * i], 6 * sizeof(double)), 0);
    }
  }

  const sim::ScannerProfile& p = in.profile;
  const sim::ScannerGeometry geometry(p);
  const kernels::Image image = geometry.kernelImage();
  std::vector<double> px(2 * n), outer(3 * n), px_b(2 * n), outer_b(3 * n);
  kernels::project(in.camera, image, in.points.data(), n, px.data(), outer.data(), ok.data());
  kernels::baseline::project(in.camera, image, in.points.data(), n, px_b.data(), outer_b.data(),
                             ok_b.data());
  EXPECT_TRUE(sameBits(ok, ok_b));
  for (std::size_t i = 0; i < n; ++i)
    if (ok[i]) {
      EXPECT_EQ(std::memcmp(&px[2 * i], &px_b[2 * i], 2 * sizeof(double)), 0);
      EXPECT_EQ(std::memcmp(&outer[3 * i], &outer_b[3 * i], 3 * sizeof(double)), 0);
    }

  const kernels::Sheet sheet = geometry.kernelSheet(p.laserCentral(p.mirrorAngle(p.lines / 3)));
  std::vector<double> X(3 * n), X_b(3 * n);
  std::vector<std::uint8_t> status(n), status_b(n);
  kernels::reconstructExact(in.camera, in.laser, image, sheet, in.pixels.data(), in.starts.data(),
                            n, X.data(), status.data());
  kernels::baseline::reconstructExact(in.camera, in.laser, image, sheet, in.pixels.data(),
                                      in.starts.data(), n, X_b.data(), status_b.data());
  EXPECT_TRUE(sameBits(status, status_b));
  int found = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (status[i] == kernels::kPoint) {
      ++found;
      EXPECT_EQ(std::memcmp(&X[3 * i], &X_b[3 * i], 3 * sizeof(double)), 0) << i;
    }
  EXPECT_GT(found, 100);  // the searches did find points

  std::vector<double> intensity(n), hit(3 * n), moved(3 * n), intensity_b(n), hit_b(3 * n),
      moved_b(3 * n);
  kernels::FanHits hits;
  hits.range = in.range_f.data();
  hits.surface = in.surface.data();
  hits.ng_x = in.ng_x.data();
  hits.ng_y = in.ng_y.data();
  hits.ng_z = in.ng_z.data();
  kernels::Surfaces surfaces;
  surfaces.rotation = in.rotation.data();
  surfaces.albedo = in.albedo.data();
  surfaces.count = 3;
  kernels::fanReturns(in.origins_f.data(), in.directions_f.data(), hits, surfaces, 0.2, n, R, t,
                      intensity.data(), hit.data(), moved.data());
  kernels::baseline::fanReturns(in.origins_f.data(), in.directions_f.data(), hits, surfaces, 0.2, n,
                                R, t, intensity_b.data(), hit_b.data(), moved_b.data());
  EXPECT_TRUE(sameBits(intensity, intensity_b));
  EXPECT_TRUE(sameBits(hit, hit_b));
  EXPECT_TRUE(sameBits(moved, moved_b));

  // Visibility rays from the hit points to the projection's port points moved by R, t: each
  // ends where it should.
  std::vector<double> vd(3 * n), vl(n), vd_b(3 * n), vl_b(n);
  kernels::visibilityRays(hit.data(), outer.data(), n, R, t, vd.data(), vl.data());
  kernels::baseline::visibilityRays(hit.data(), outer.data(), n, R, t, vd_b.data(), vl_b.data());
  EXPECT_TRUE(sameBits(vd, vd_b));
  EXPECT_TRUE(sameBits(vl, vl_b));
  for (std::size_t i = 0; i < n; ++i) {
    if (!ok[i] || !std::isfinite(hit[3 * i])) continue;
    for (int k = 0; k < 3; ++k) {
      const double* o = &outer[3 * i];
      const double moved_k = R[3 * k] * o[0] + R[3 * k + 1] * o[1] + R[3 * k + 2] * o[2] + t[k];
      EXPECT_NEAR(hit[3 * i + k] + vl[i] * vd[3 * i + k], moved_k, 1e-12 * (1 + vl[i]));
    }
  }

  // Peak spans over the random pixels and points (most neighbours far apart, a few close).
  std::vector<double> span(n), lo(n), hi(n), span_b(n), lo_b(n), hi_b(n);
  kernels::peakSpans(in.pixels.data(), in.points.data(), n, in.profile.height_px, 4.0, 2.0,
                     span.data(), lo.data(), hi.data());
  kernels::baseline::peakSpans(in.pixels.data(), in.points.data(), n, in.profile.height_px, 4.0,
                               2.0, span_b.data(), lo_b.data(), hi_b.data());
  EXPECT_TRUE(sameBits(span, span_b));
  EXPECT_TRUE(sameBits(lo, lo_b));

  // The sensor effects' stripe widths (hit points as views, the outer points as normals) and
  // the undistortion of the random pixels taken as normalised coordinates.
  const double sheet_normal[3] = {0.8, 0.6, 0.0};
  std::vector<double> sw(n), sa(n), sw_b(n), sa_b(n);
  kernels::stripeWidths(outer.data(), in.points.data(), intensity.data(), n, sheet_normal, 1.2,
                        0.002, 1866.0, sw.data(), sa.data());
  kernels::baseline::stripeWidths(outer.data(), in.points.data(), intensity.data(), n, sheet_normal,
                                  1.2, 0.002, 1866.0, sw_b.data(), sa_b.data());
  EXPECT_TRUE(sameBits(sw, sw_b));
  EXPECT_TRUE(sameBits(sa, sa_b));
  std::vector<double> xd(2 * n), und(2 * n), und_b(2 * n), uok(n), uok_b(n);
  for (std::size_t i = 0; i < 2 * n; ++i) xd[i] = in.pixels[i] / 2000.0 - 0.3;
  const double k[4] = {-0.08, 0.01, 1e-4, -1e-4};
  kernels::undistort(k, xd.data(), n, und.data(), uok.data());
  kernels::baseline::undistort(k, xd.data(), n, und_b.data(), uok_b.data());
  EXPECT_TRUE(sameBits(und, und_b));
  EXPECT_TRUE(sameBits(uok, uok_b));
  EXPECT_TRUE(sameBits(hi, hi_b));

  std::vector<double> e(n), e_b(n);
  kernels::exponential(in.x.data(), n, e.data());
  kernels::baseline::exponential(in.x.data(), n, e_b.data());
  EXPECT_TRUE(sameBits(e, e_b));
}

// The rows whose centres (row + 0.5) lie between two neighbouring samples, v_lo included and
// v_hi not, clipped to the image; and where the stripe between them is continuous.
TEST(ScanKernels, PeakSpansAreTheRowCentresBetweenNeighbours) {
  const int rows = 100;
  // Six pairs of samples, their pixels (u v, u v); their points close together or 4 cm apart.
  const std::vector<double> pixels = {5,  10.2, 6,  12.7,   // rows 10 to 12
                                      6,  11.5, 7,  10.2,   // falling; v_hi on a centre: row 10
                                      7,  10.2, 8,  10.2,   // no height: no rows, not continuous
                                      8,  -0.7, 9,  2.9,    // below the image: rows 0 to 2
                                      9,  98.4, 10, 101.0,  // past it: rows 98, 99
                                      10, 90,   11, 95};    // 5 rows apart: a depth edge
  std::vector<double> span(2), lo(2), hi(2);
  const double near[6] = {0, 0, 3, 0.001, 0.002, 3}, far[6] = {0, 0, 3, 0.04, 0, 3};
  struct Case {
    int pair;
    bool close;
    double ok, begin, end;
  };
  const Case cases[] = {{0, true, 1, 10, 13}, {1, true, 1, 10, 11},  {2, true, 0, 10, 10},
                        {3, true, 1, 0, 3},   {4, true, 1, 98, 100}, {5, true, 0, 90, 95},
                        {0, false, 0, 10, 13}};
  for (const Case& c : cases) {
    const double* p = &pixels[4 * c.pair];
    kernels::peakSpans(p, c.close ? near : far, 2, rows, 4.0, 0.03, span.data(), lo.data(),
                       hi.data());
    EXPECT_EQ(span[0], c.ok) << c.pair << " " << c.close;
    EXPECT_EQ(lo[0], c.begin) << c.pair;
    EXPECT_EQ(hi[0], c.end) << c.pair;
  }
}

// docs/scanner-model.md §4.5 by hand: albedo times the incidence cosine, two-way attenuation and
// 1/R^2, with the normal turned by the struck surface's rotation (its length must not count),
// the hit point at origin + R d, and nothing (NaN) for a miss or a scene without surfaces.
TEST(ScanKernels, ReturnStrengthIsAlbedoIncidenceAttenuationAndSpreading) {
  // Two rays along +z from the origin; surface 1 is turned 90 degrees about x, so that its
  // normal (0, -2, 0) in its own frame is (0, 0, -2) in the fan's: head-on for the first ray.
  const float origins[9] = {0, 0, 0, 1, 0, 0, 0, 0, 0};
  const float c = std::cos(0.6f), s = std::sin(0.6f);
  const float directions[9] = {0, 0, 1, 0, s, c, 0, 0, 1};
  const float range[3] = {2.0f, 3.0f, 1.0f};
  const unsigned surface[3] = {1, 0, 7};  // the third: a miss
  const float ng_x[3] = {0, 0, 1}, ng_y[3] = {-2, 0, 0}, ng_z[3] = {0, -0.5f, 0};
  const double rotation[18] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 0, 0, 0, -1, 0, 1, 0};
  const double albedo[2] = {0.3, 0.8};
  const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, no_move[3] = {0, 0, 0};
  const double attenuation = 0.25;
  kernels::FanHits hits;
  hits.range = range;
  hits.surface = surface;
  hits.ng_x = ng_x;
  hits.ng_y = ng_y;
  hits.ng_z = ng_z;
  kernels::Surfaces surfaces;
  surfaces.rotation = rotation;
  surfaces.albedo = albedo;
  surfaces.count = 2;
  double intensity[3], points[9], moved[9];
  kernels::fanReturns(origins, directions, hits, surfaces, attenuation, 3, identity, no_move,
                      intensity, points, moved);
  EXPECT_NEAR(intensity[0], 0.8 * std::exp(-2 * 0.25 * 2.0) / 4.0, 1e-15);
  // Surface 0's normal is -z; the ray meets it at 0.6 rad.
  EXPECT_NEAR(intensity[1], 0.3 * std::cos(0.6) * std::exp(-2 * 0.25 * 3.0) / 9.0, 1e-7);
  EXPECT_TRUE(std::isnan(intensity[2]));
  EXPECT_TRUE(std::isnan(points[6]));
  EXPECT_DOUBLE_EQ(points[2], 2.0);
  EXPECT_DOUBLE_EQ(points[3], 1.0);
  EXPECT_NEAR(points[4], 3.0 * s, 1e-7);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(moved[k], points[k]);

  surfaces = kernels::Surfaces{};
  kernels::fanReturns(origins, directions, hits, surfaces, attenuation, 3, identity, no_move,
                      intensity, points, moved);
  for (const double value : intensity) EXPECT_TRUE(std::isnan(value));
}

// The kernels' exponential against the C library's, over the whole range and densely where
// the scanner uses it (two-way attenuation: -2 c R down to about -40).
TEST(ScanKernels, ExponentialIsWithinTwoUlp) {
  std::vector<double> x;
  for (int i = 0; i <= 200000; ++i) x.push_back(-40.0 + 40.0 * i / 200000.0);
  for (int i = 0; i <= 20000; ++i) x.push_back(-708.0 + 1417.0 * i / 20000.0);
  std::vector<double> e(x.size());
  sim::kernels::exponential(x.data(), x.size(), e.data());
  double worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double ref = std::exp(x[i]);
    // In units of the last place of the reference (glibc's exp is within 1 ulp of exact).
    worst = std::max(worst, std::abs(e[i] - ref) / (std::nextafter(ref, INFINITY) - ref));
  }
  EXPECT_LE(worst, 2.0);
  RecordProperty("worst_ulp", std::to_string(worst));
  // Beyond the range: clamped, never infinite or NaN.
  const double far[2] = {-1000.0, 1000.0};
  double out[2];
  sim::kernels::exponential(far, 2, out);
  EXPECT_NEAR(out[0] / std::exp(-708.0), 1.0, 1e-15);
  EXPECT_NEAR(out[1] / std::exp(709.0), 1.0, 1e-15);
}

}  // namespace
}  // namespace pipescan::test
