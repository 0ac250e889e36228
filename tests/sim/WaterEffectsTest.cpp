// Sensor effect 6, the water's scattering (sim/README.md "Sensor effects"): the laws against
// direct integrals, and scans against the laws, every other noise source off.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "ScanTestUtil.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/sim/scanner/WaterScattering.hpp"

namespace pipescan::test {
namespace {

// The integral of f over [a, b] by the midpoint rule in n steps.
template <typename F>
double integrate(F f, double a, double b, int n = 200000) {
  double sum = 0;
  const double h = (b - a) / n;
  for (int i = 0; i < n; ++i) sum += f(a + (i + 0.5) * h);
  return sum * h;
}

TEST(WaterScattering, PhaseFunctionsIntegrateToOneAndTheForwardShareIsTheirFrontHalf) {
  for (const double g : {0.0, 0.5, 0.924}) {
    auto p = [&](double mu) { return 2 * M_PI * sim::henyeyGreenstein(g, mu); };
    EXPECT_NEAR(integrate(p, -1, 1), 1.0, 1e-6) << g;
    EXPECT_NEAR(integrate(p, 0, 1), sim::forwardShare(g), 1e-6) << g;
  }
  EXPECT_NEAR(sim::forwardShare(0.924), 0.983, 1e-3);
  // Lambert's sphere sends all it reflects somewhere: its phase law integrates to 1.
  EXPECT_NEAR(
      integrate([](double a) { return 2 * M_PI * std::sin(a) * sim::lambertSphere(a); }, 0, M_PI),
      1.0, 1e-6);
}

TEST(WaterScattering, PeakShiftIsTheMaximumOfAStripeOnASlope) {
  const double A = 0.01, sigma = 1.2;
  for (const double r : {-0.5, -0.1, 0.01, 0.2, 0.6}) {  // slope x sigma / A
    const double s = r * A / sigma;
    double best_x = 0, best = -1e300;
    for (double x = -sigma; x <= sigma; x += 1e-5) {  // the maximum nearest 0 (|x| < sigma)
      const double v = A * std::exp(-x * x / (2 * sigma * sigma)) + s * x;
      if (v > best) best = v, best_x = x;
    }
    EXPECT_NEAR(sim::peakShiftPx(s, sigma, A), best_x, 2e-5) << r;
  }
  EXPECT_NEAR(sim::peakShiftPx(1e-4 * A / 1.2, 1.2, A), 1e-4 * 1.2, 1e-9);  // s sigma^2 / A
  EXPECT_TRUE(std::isnan(sim::peakShiftPx(0.7 * A / sigma, sigma, A)));     // swamped: no maximum
}

TEST(WaterScattering, HaloHasTheSmallAngleLimits) {
  sim::Water w;
  w.attenuation_per_m = 1;
  w.forward_scatter_rad = 0.05;
  const double f = 1866, s0 = 1.2, F = sim::forwardShare(w.scattering_asymmetry);
  w.scattering_per_m = 1e-4;  // one scattering at most: phi / sqrt(3), light F b L
  auto h = sim::forwardHalo(w, 6, f, s0);
  EXPECT_NEAR(h.sigma_px, f * 0.05 / std::sqrt(3.0), 1e-2);
  EXPECT_NEAR(h.peak_share / (F * 1e-4 * 6 * s0 / std::hypot(h.sigma_px, s0)), 1.0, 1e-3);
  w.scattering_per_m = 1;  // many: phi sqrt(F b L / 3)
  h = sim::forwardHalo(w, 20, f, s0);
  EXPECT_NEAR(h.sigma_px / (f * 0.05 * std::sqrt(F * 20 / 3.0)), 1.0, 1e-6);
  w.scattering_per_m = 0;
  EXPECT_EQ(sim::forwardHalo(w, 6, f, s0).peak_share, 0.0);
}

// glowAt takes the length of ray a pixel sees as r^2 / (f D). Here the same glow is integrated
// directly: the stretch of the ray whose pinhole columns fall in one pixel, found by bisection,
// and along it the scattered light b p(theta) exp(-c (t + r)) / r^2 of every element.
TEST(WaterScattering, GlowIsTheSingleScatteringIntegralOverAPixel) {
  sim::Water w;
  w.attenuation_per_m = 0.4;
  w.scattering_per_m = 0.3;
  const double f = 1866, s0 = 1.2;
  const Eigen::Vector3d o(0.3, 0.05, 0.02), d = Eigen::Vector3d(-0.12, 0.02, 1).normalized();
  auto column = [&](double t) {
    const Eigen::Vector3d X = o + t * d;
    return f * X.x() / X.z();
  };
  for (const double t0 : {0.4, 1.0, 2.5}) {
    const double u0 = column(t0);
    auto solve = [&](double u) {  // the column falls along the ray
      double lo = 0.05, hi = 10;
      for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        (column(mid) > u ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    };
    auto pixel = [&](double u_centre) {
      const double a = solve(u_centre + 0.5), b = solve(u_centre - 0.5);
      return integrate(
          [&](double t) {
            const Eigen::Vector3d X = o + t * d;
            const double r = X.norm();
            const double beta =
                w.scattering_per_m * sim::henyeyGreenstein(w.scattering_asymmetry, -d.dot(X) / r);
            return sim::glowIntensity(beta, s0, 1.0, r, std::exp(-w.attenuation_per_m * (t + r)));
          },
          std::min(a, b), std::max(a, b), 20000);
    };
    const sim::Glow glow = sim::glowAt(w, s0, f, o + t0 * d, d, t0, 1.0);
    EXPECT_NEAR(glow.intensity / pixel(u0), 1.0, 1e-4) << t0;
    const double slope = (pixel(u0 + 1) - pixel(u0 - 1)) / 2;
    EXPECT_NEAR(glow.slope_per_px / slope, 1.0, 2e-3) << t0;
  }
}

// The scanner's fast forms against the laws they stand for: glowMany (vectorised
// exponentials, no branches) against glowAt, the halo's table against forwardHalo.
TEST(WaterScattering, FastFormsAgreeWithTheLaws) {
  sim::Water w;
  w.attenuation_per_m = 0.5;
  w.scattering_per_m = 0.3;
  core::Rng rng(5);
  const std::size_t n = 1000;
  std::vector<Eigen::Vector3d> X(n), d(n);
  std::vector<double> t(n), gain(n), intensity(n), slope(n);
  for (std::size_t j = 0; j < n; ++j) {
    X[j] = {rng.uniform(-1.5, 1.5), rng.uniform(-1, 1), rng.uniform(0.1, 6)};
    if (j % 97 == 0) X[j].z() = -0.5;  // behind the camera: no glow
    d[j] = (X[j] - Eigen::Vector3d(0.3, 0, 0)).normalized();
    t[j] = (X[j] - Eigen::Vector3d(0.3, 0, 0)).norm();
    gain[j] = rng.uniform(0.3, 1);
  }
  sim::GlowScratch scratch;
  sim::glowMany(w, 1.2, 1866, X.data(), d.data(), t.data(), gain.data(), n, intensity.data(),
                slope.data(), scratch);
  for (std::size_t j = 0; j < n; ++j) {
    const sim::Glow g = sim::glowAt(w, 1.2, 1866, X[j], d[j], t[j], gain[j]);
    EXPECT_NEAR(intensity[j], g.intensity, 1e-12 * std::abs(g.intensity)) << j;
    EXPECT_NEAR(slope[j], g.slope_per_px, 1e-11 * std::abs(g.slope_per_px)) << j;
  }
  const sim::HaloTable table(w, 1866, 1.2, 30);
  double worst = 0;
  for (double L = 0.003; L < 35; L *= 1.01) {  // beyond 30 m: the law itself
    const double law = sim::forwardHalo(w, L, 1866, 1.2).peak_share;
    worst = std::max(worst, std::abs(table.peakShare(L) / law - 1));
  }
  EXPECT_LT(worst, 1e-3);  // linear between 1 cm steps
}

TEST(WaterScattering, PoissonCountsHaveTheirMeanAndVariance) {
  for (const double mean : {0.3, 7.0, 40.0, 300.0}) {
    core::Rng rng(11);
    double sum = 0, sum2 = 0;
    const int n = 40000;
    for (int i = 0; i < n; ++i) {
      const double k = static_cast<double>(rng.poisson(mean));
      sum += k;
      sum2 += k * k;
    }
    const double m = sum / n, var = sum2 / n - m * m;
    EXPECT_NEAR(m, mean, 5 * std::sqrt(mean / n)) << mean;
    EXPECT_NEAR(var / mean, 1.0, 0.05) << mean;
  }
}

// Floor only, 3 m below the scanner, water with particles: each particle in the sheet is a
// spot of its own, triangulated where it is (on the laser's sheet; the detector gives its row's
// centre, so within half a pixel, r / (2 f), of it), between the port and the floor; their
// number grows with the density as Poisson's law says.
TEST(WaterScattering, ParticlesAreFalsePeaksOnTheSheetBetweenThePortAndTheSurface) {
  sim::ScannerProfile p = quiet();
  p.sensor.sheet_thickness_m = 0.002;
  auto scan = [&](double per_litre, std::uint64_t seed) {
    auto scene = parse(kFloorOnly);
    scene.water.particles_per_m3 = per_litre * 1000;
    return scanFrom(scene, p, {0, 0, 3}, {0, 0, 0}, 0.0, sim::ReconstructionModel::kExact, seed);
  };
  const auto clear = scan(0, 1);
  std::vector<int> counts;
  for (const double per_litre : {2.0, 4.0}) {
    const auto s = scan(per_litre, 1);
    int water = 0, off = 0, beyond = 0;
    for (const auto& q : s.points) {
      if (q.label != core::kLabelNone) continue;
      ++water;
      off += (xyz(q) - g(q)).norm() > g(q).norm() / 1866.0;  // twice half a pixel
      beyond += g(q).norm() > 3.0 || g(q).norm() < 0.05;
    }
    std::printf("%.0f particles per litre: %d false peaks of %zu points (clear: %zu)\n", per_litre,
                water, s.points.size(), clear.points.size());
    EXPECT_EQ(off, 0);
    EXPECT_EQ(beyond, 0);
    counts.push_back(water);
  }
  EXPECT_GT(counts[0], 100);
  // Twice the density, twice the particles: within 4 standard deviations of the ratio.
  const double ratio = static_cast<double>(counts[1]) / counts[0];
  EXPECT_NEAR(ratio, 2.0, 4 * 2.0 * std::sqrt(1.0 / counts[0] + 1.0 / counts[1]));
  for (const auto& q : clear.points) ASSERT_NE(q.label, core::kLabelNone);
}

// Glow false peaks need very turbid water (b = 2.5 per metre) and a threshold 20000 times under the
// paper's: then the brightest stretch of lit water each row sees is a point on the laser's
// sheet, near the port.
TEST(WaterScattering, TurbidWaterGlowsIntoFalsePeaksNearThePort) {
  sim::ScannerProfile p = quiet();
  p.detection_threshold = 1e-7;
  auto scene = parse(kFloorOnly);
  scene.water.attenuation_per_m = 5.0;  // half of it absorbed: the floor's light is lost
  scene.water.scattering_per_m = 2.5;
  const auto s = scanFrom(scene, p, {0, 0, 3}, {0, 0, 0}, 0.0);
  int water = 0, off = 0, far = 0;
  for (const auto& q : s.points) {
    if (q.label != core::kLabelNone) continue;
    ++water;
    off += (xyz(q) - g(q)).norm() > g(q).norm() / 1866.0;
    far += g(q).norm() > 1.0;
  }
  std::printf("turbid water (c = 5, b = 2.5 /m): %d glow peaks of %zu points\n", water,
              s.points.size());
  EXPECT_GT(water, 1000);
  EXPECT_EQ(off, 0);
  EXPECT_EQ(far, 0);
  // In the paper's pool water the glow is far below any threshold: no glow peak at all. On
  // the axis at 3 m it is b p(theta) / (f D) x sqrt(2 pi) pi sigma0 x exp(-c (t + r)):
  scene.water.attenuation_per_m = 0.2;
  scene.water.scattering_per_m = 0.1;
  const Eigen::Vector3d port(0.3, 0, 0), X(0, 0, 3);
  const double pool =
      sim::glowAt(scene.water, 1.0, 1866, X, (X - port).normalized(), (X - port).norm(), 1.0)
          .intensity;
  std::printf(
      "pool water (c 0.2, b 0.1 /m): glow on the axis at 3 m %.2g (threshold 0.002, the "
      "floor's return there 0.01)\n",
      pool);
  EXPECT_LT(pool, 1e-3 * 0.002);  // 3000 times under the threshold
  p.detection_threshold = 0.002;
  for (const auto& q : scanFrom(scene, p, {0, 0, 3}, {0, 0, 0}, 0.0).points)
    ASSERT_NE(q.label, core::kLabelNone);
}

// The halo of forward-scattered light lifts a stripe's pixels: a floor just too faint to detect
// in clear water is found where intensity x (1 + the halo's peak share) clears the threshold.
TEST(WaterScattering, TheHaloLiftsFaintStripesOverTheThreshold) {
  sim::ScannerProfile p = quiet();
  const auto scene_clear = parse(kFloorOnly);
  p.detection_threshold = 0;
  const auto all = scanFrom(scene_clear, p, {0, 0, 3}, {0, 0, 0}, 0.0);
  double brightest = 0;
  for (const auto& q : all.points) brightest = std::max<double>(brightest, q.intensity);
  p.detection_threshold = 0.9 * brightest;
  auto scene = scene_clear;
  scene.water.scattering_per_m = 0.2;  // all of c scatters
  const auto clear = scanFrom(scene_clear, p, {0, 0, 3}, {0, 0, 0}, 0.0);
  const auto turbid = scanFrom(scene, p, {0, 0, 3}, {0, 0, 0}, 0.0);
  // The law on the threshold-free scan: a point's water path is its laser and camera paths.
  const double f = p.fx_px * scene.water.refractive_index;
  int predicted = 0;
  for (const auto& q : all.points) {
    const double path = 2 * g(q).norm();
    const auto h = sim::forwardHalo(scene.water, path, f, p.sensor.stripe_sigma_px);
    predicted += q.intensity * (1 + h.peak_share) >= p.detection_threshold;
  }
  std::printf("halo: %zu points in clear water, %zu with b = 0.2 /m, %d by the law\n",
              clear.points.size(), turbid.points.size(), predicted);
  EXPECT_GT(turbid.points.size(), clear.points.size() + 50);
  EXPECT_NEAR(static_cast<double>(turbid.points.size()) / predicted, 1.0, 0.03);
}

// A sheet that would hold millions of particles a line is refused, naming the scene's water,
// before any time or memory goes into it.
TEST(WaterScattering, AnImpossibleParticleLoadIsRefused) {
  sim::ScannerProfile p = quiet();
  p.sensor.sheet_thickness_m = 0.05;
  auto scene = parse(kFloorOnly);
  scene.water.particles_per_m3 = 1e6;  // 1000 per litre, the scene file's limit
  try {
    scanFrom(scene, p, {0, 0, 3}, {0, 0, 0}, 0.0);
    FAIL() << "accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("particles in one line"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("case.yaml"), std::string::npos) << e.what();
  }
  p.sensor.sheet_thickness_m = 0.002;
  scene.water.particles_per_m3 = 2000;  // 2 per litre: far under the limit
  EXPECT_GT(scanFrom(scene, p, {0, 0, 3}, {0, 0, 0}, 0.0).points.size(), 1000u);
}

TEST(WaterScattering, ScansInScatteringWaterAreTheSameBytesWithAnyThreads) {
  const auto p = sim::loadProfile(sourceDir() / "sim" / "profiles" / "realistic.yaml");
  auto structure =
      sim::loadScene(sourceDir() / "scenes" / "test-structure.yaml", sourceDir() / "models");
  structure.water.attenuation_per_m = 0.4;
  structure.water.scattering_per_m = 0.22;
  structure.water.particles_per_m3 = 5000;
  EXPECT_TRUE(sameBytesWithAnyThreads(structure, p));
}

}  // namespace
}  // namespace pipescan::test
