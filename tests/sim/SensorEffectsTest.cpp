// The sensor effects (sim/README.md "Sensor effects"): each against its law, on scans made
// with that effect alone (every other noise source off), with tolerances from the number of
// points and the approximations named in each test.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "ScanKernelsBaseline.hpp"
#include "ScanTestUtil.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/sim/scanner/SensorEffects.hpp"

namespace pipescan::test {
namespace {

// Floor points near the image centre (tangent of the view angle below 0.03) of a scan looking
// straight down from `height`.
std::vector<core::LabelledPoint> centralFloor(const sim::Scan& scan, double max_tan = 0.03) {
  std::vector<core::LabelledPoint> out;
  for (const auto& p : scan.points)
    if (p.label == core::kLabelFloor && std::hypot(p.gx / p.gz, p.gy / p.gz) < max_tan)
      out.push_back(p);
  return out;
}

struct Stats {
  double mean = 0, std = 0, intensity = 0;
  int n = 0;
};
Stats depthStats(const std::vector<core::LabelledPoint>& points) {
  Stats s;
  double sum = 0, sum2 = 0, si = 0;
  for (const auto& p : points) {
    const double dz = p.z - p.gz;
    sum += dz;
    sum2 += dz * dz;
    si += p.intensity;
  }
  s.n = static_cast<int>(points.size());
  s.mean = sum / s.n;
  s.std = std::sqrt(sum2 / s.n - s.mean * s.mean);
  s.intensity = si / s.n;
  return s;
}

// Depth per pixel of column error near the axis: z^2 / (f_water b) (the triangulation law the
// scanner's noise test checks), f_water = fx n_water for a flat port.
double depthPerPixel(const sim::ScannerProfile& p, double z) {
  return z * z / (p.fx_px * 1.333 * p.mirror_m.norm());
}

TEST(SensorEffects, StripeInformationIsTheSumOfSquaredSlopesOverThePixels) {
  // The closed form (an integral) against the sum over pixel centres of the clipped stripe's
  // squared slopes, averaged over sub-pixel positions: within 1 % for stripes of 1 px and more
  // unclipped or clipped at half the peak; clipped at a tenth, the plateau's steep edges fall
  // on few pixels: within 5 %.
  for (const double s : {1.0, 1.5, 2.5}) {
    for (const double clip : {0.0, 0.5, 0.1}) {
      const double A = 1.0, sat = clip * A;
      double sum = 0;
      const int offsets = 32;
      for (int o = 0; o < offsets; ++o) {
        const double c = static_cast<double>(o) / offsets;
        for (int k = -40; k <= 40; ++k) {
          const double x = k - c, value = A * std::exp(-x * x / (2 * s * s));
          if (sat > 0 && value > sat) continue;  // a saturated pixel has no slope
          const double slope = value * x / (s * s);
          sum += slope * slope;
        }
      }
      sum /= offsets;
      EXPECT_NEAR(sim::stripeInformation(A, s, sat), sum, (clip == 0.1 ? 0.05 : 0.01) * sum)
          << s << " " << clip;
    }
  }
  // Unclipped, the bound is noise / A sqrt(2 s / sqrt(pi)).
  EXPECT_NEAR(sim::signalSigmaPx(0.01, 1.5, 0, 0.001), 0.1 * std::sqrt(3.0 / std::sqrt(M_PI)),
              1e-12);
}

TEST(SensorEffects, SignalNoiseFollowsTheCramerRaoBound) {
  sim::ScannerProfile p = quiet();
  p.detection_threshold = 0;  // every peak found: the noise alone is measured
  p.sensor.noise_floor = 0.002;
  p.sensor.stripe_sigma_px = 1.5;
  const auto scene = parse(kFloorOnly);
  for (const double z : {2.0, 3.0}) {
    const auto points = centralFloor(scanFrom(scene, p, {0, 0, z}, {0, 0, 0}, 1.0));
    ASSERT_GT(points.size(), 500u);
    const Stats s = depthStats(points);
    const double expected = depthPerPixel(p, z) * sim::signalSigmaPx(s.intensity, 1.5, 0, 0.002);
    std::printf("signal noise at %.0f m (intensity %.4f): %.2f mm, bound %.2f mm\n", z, s.intensity,
                s.std * 1e3, expected * 1e3);
    // sqrt(2 / n) of the spread from the sample (n > 500: 6 %), the paraxial scale 5 %.
    EXPECT_NEAR(s.std, expected, 0.15 * expected) << z;
  }
}

TEST(SensorEffects, DetectionIsAProbabilityNearTheThreshold) {
  sim::ScannerProfile p = quiet();
  p.detection_threshold = 0;
  const auto scene = parse(kFloorOnly);
  // Every central point's intensity, then a threshold at their median with camera noise of a
  // fifth of it: each row is found with probability Phi((A - T) / sigma).
  const auto all = centralFloor(scanFrom(scene, p, {0, 0, 3}, {0, 0, 0}, 0.0), 0.1);
  std::vector<double> intensity;
  for (const auto& q : all) intensity.push_back(q.intensity);
  std::nth_element(intensity.begin(), intensity.begin() + intensity.size() / 2, intensity.end());
  const double T = intensity[intensity.size() / 2], sigma = 0.05 * T;
  double expected = 0;
  for (const auto& q : all) expected += sim::detectionProbability(q.intensity, T, sigma);
  p.detection_threshold = T;
  p.sensor.noise_floor = sigma;
  const auto found = centralFloor(scanFrom(scene, p, {0, 0, 3}, {0, 0, 0}, 1.0), 0.1);
  std::printf("detection near the threshold: %zu of %zu found, expected %.0f\n", found.size(),
              all.size(), expected);
  // Binomial spread: at most sqrt(n) / 2, 4 of them; the view cone's edge moves a little with
  // the noise (1 %).
  EXPECT_NEAR(static_cast<double>(found.size()), expected,
              2.0 * std::sqrt(static_cast<double>(all.size())) + 0.01 * expected);
  EXPECT_GT(found.size(), all.size() / 4);  // neither all nor none
  EXPECT_LT(found.size(), all.size() * 3 / 4);
  // A hard threshold (no noise) finds exactly the points at or above it.
  p.sensor.noise_floor = 0;
  const auto hard = centralFloor(scanFrom(scene, p, {0, 0, 3}, {0, 0, 0}, 1.0), 0.1);
  std::size_t above = 0;
  for (const auto& q : all) above += q.intensity >= T;
  EXPECT_NEAR(static_cast<double>(hard.size()), static_cast<double>(above), 0.01 * above);
}

TEST(SensorEffects, SaturationCapsTheIntensityAndFlattensTheStripe) {
  sim::ScannerProfile p = quiet();
  p.sensor.noise_floor = 0.002;
  p.sensor.stripe_sigma_px = 1.5;
  const auto scene = parse(kFloorOnly);
  const Stats bright = depthStats(centralFloor(scanFrom(scene, p, {0, 0, 1.5}, {0, 0, 0}, 1.0)));
  p.sensor.saturation = bright.intensity / 4;
  const auto points = centralFloor(scanFrom(scene, p, {0, 0, 1.5}, {0, 0, 0}, 1.0));
  const Stats s = depthStats(points);
  double brightest = 0;
  for (const auto& q : points) brightest = std::max<double>(brightest, q.intensity);
  EXPECT_LE(brightest, p.sensor.saturation * (1 + 1e-6));
  const double clipped =
      depthPerPixel(p, 1.5) * sim::signalSigmaPx(bright.intensity, 1.5, p.sensor.saturation, 0.002);
  const double unclipped =
      depthPerPixel(p, 1.5) * sim::signalSigmaPx(bright.intensity, 1.5, 0, 0.002);
  std::printf("saturated at a quarter of the peak: %.3f mm (law %.3f mm; unsaturated %.3f mm)\n",
              s.std * 1e3, clipped * 1e3, unclipped * 1e3);
  EXPECT_NEAR(s.std, clipped, 0.15 * clipped);
  EXPECT_GT(s.std, 2.0 * bright.std);  // a plateau has no slope: the peak is found worse
}

TEST(SensorEffects, SpeckleFollowsDorschsLaw) {
  // Dorsch, Hausler and Herrmann (1994): along the illumination, dz = C lambda / (2 pi sin u
  // sin theta), u the observation aperture's half angle, theta the triangulation angle; in
  // water lambda / n and sin u = D / (2 R) for an entrance pupil D = f / F# at range R. The
  // scanner draws it on the image side (C lambda F# / (pi p) pixels): both must agree.
  sim::ScannerProfile p = quiet();
  p.sensor.speckle_contrast = 1.0;
  p.sensor.f_number = 8.0;
  const double lambda = p.sensor.wavelength_m, n_w = 1.333;
  const double D = p.fx_px * p.sensor.pixel_pitch_m / p.sensor.f_number;
  const auto scene = parse(kFloorOnly);
  const auto scan = scanFrom(scene, p, {0, 0, 3}, {0, 0, 0}, 1.0);
  const Eigen::Vector3d laser_exit(0.3, 0, 0.062);  // where the fan leaves the port (mm off)
  double ratio2 = 0;
  int n = 0;
  for (const auto& q : scan.points) {
    if (q.label != core::kLabelFloor) continue;
    const Eigen::Vector3d truth = g(q), l = (truth - laser_exit).normalized(),
                          v = truth.normalized();
    const double sin_theta = l.cross(v).norm(), R = truth.norm();
    const double sin_u = D / (2 * R);
    const double dz = 1.0 * (lambda / n_w) / (2 * M_PI * sin_u * sin_theta);
    const double along = (xyz(q) - truth).dot(l);
    ratio2 += along * along / (dz * dz);
    ++n;
  }
  ASSERT_GT(n, 50000);
  const double ratio = std::sqrt(ratio2 / n);
  std::printf("speckle: measured / Dorsch's law = %.3f over %d points (%.2f px on the image)\n",
              ratio, n, sim::speckleSigmaPx(p.sensor));
  // Paraxial refraction (the port bends the pupil's rays by up to 20 degrees off axis): 10 %.
  EXPECT_NEAR(ratio, 1.0, 0.10);
}

TEST(SensorEffects, ObliqueSurfacesWidenTheStripeByTheBandLaw) {
  // Sheet normal x, surface normal tilted by beta about y, camera looking at angle theta about
  // y: the band t / cos(beta) seen foreshortened by |cos(beta + theta)|.
  sim::SensorEffects e;
  e.stripe_sigma_px = 1.0;
  e.sheet_thickness_m = 0.004;
  const double px_per_m = 500;
  for (const double beta : {0.0, 0.3, 0.7, 1.2})
    for (const double theta : {0.0, 0.2, -0.3}) {
      const Eigen::Vector3d n(std::sin(beta), 0, -std::cos(beta)),
          view(std::sin(theta), 0, std::cos(theta));
      const double band =
          0.25 * 0.004 / std::cos(beta) * std::abs(std::cos(beta + theta)) * px_per_m;
      EXPECT_NEAR(sim::stripeSigmaPx(e, Eigen::Vector3d::UnitX(), n, view, px_per_m),
                  std::hypot(1.0, band), 1e-9)
          << beta << " " << theta;
    }
}

TEST(SensorEffects, VectorisedKernelsAgreeWithTheirPlainReferences) {
  core::Rng rng(9);
  const std::size_t n = 2000;
  std::vector<double> normals(3 * n), views(3 * n), intensity(n), sigma(n), amplitude(n);
  sim::SensorEffects e;
  e.stripe_sigma_px = 1.2;
  e.sheet_thickness_m = 0.002;
  const Eigen::Vector3d sheet = Eigen::Vector3d(0.9, 0.1, -0.2).normalized();
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      normals[3 * i + k] = rng.uniform(-1, 1);
      views[3 * i + k] = rng.uniform(-1, 1) + (k == 2 ? 3.0 : 0.0);
    }
    intensity[i] = rng.uniform(0, 0.1);
  }
  const double px_per_m = 1866;
  sim::kernels::stripeWidths(normals.data(), views.data(), intensity.data(), n, sheet.data(),
                             e.stripe_sigma_px, e.sheet_thickness_m, px_per_m, sigma.data(),
                             amplitude.data());
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d normal(&normals[3 * i]), view(&views[3 * i]);
    const double s = sim::stripeSigmaPx(e, sheet, normal.normalized(), view.normalized(),
                                        px_per_m / view.norm());
    EXPECT_NEAR(sigma[i], s, 1e-12 * s) << i;
    EXPECT_NEAR(amplitude[i], intensity[i] * 1.2 / s, 1e-12) << i;
  }
  // Undistortion: the kernel's five Newton steps and the plain iteration, and both invert
  // the distortion.
  const std::array<double, 4> k{-0.08, 0.01, 1e-4, -1e-4};
  std::vector<double> xd(2 * n), x(2 * n), ok(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d ideal(rng.uniform(-0.5, 0.5), rng.uniform(-0.4, 0.4));
    const Eigen::Vector2d d = sim::distortNormalized(k, ideal);
    xd[2 * i] = d.x();
    xd[2 * i + 1] = d.y();
  }
  sim::kernels::undistort(k.data(), xd.data(), n, x.data(), ok.data());
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(ok[i], 1.0) << i;
    const Eigen::Vector2d plain = sim::undistortNormalized(k, {xd[2 * i], xd[2 * i + 1]});
    EXPECT_LT((plain - Eigen::Vector2d(x[2 * i], x[2 * i + 1])).norm(), 1e-13) << i;
    EXPECT_LT((sim::distortNormalized(k, plain) - Eigen::Vector2d(xd[2 * i], xd[2 * i + 1])).norm(),
              1e-13);
  }
}

// The fan angle (air) of the light that lit a point: the fan ray of line `line` through it.
double fanAngleOf(const sim::ScannerGeometry& geometry, int line, const Eigen::Vector3d& X) {
  const auto& p = geometry.profile();
  auto miss = [&](double alpha) {
    const auto ray = geometry.laserRay(p.mirrorAngle(line), alpha);
    const Eigen::Vector3d w = X - ray->origin;
    return (w - w.dot(ray->direction) * ray->direction).squaredNorm();
  };
  double lo = -p.fan_half_angle_rad, hi = p.fan_half_angle_rad;
  for (int i = 0; i < 100; ++i) {  // golden section
    const double a = hi - 0.618034 * (hi - lo), b = lo + 0.618034 * (hi - lo);
    (miss(a) < miss(b) ? hi : lo) = miss(a) < miss(b) ? b : a;
  }
  return 0.5 * (lo + hi);
}

TEST(SensorEffects, TheFanFallsOffAsItsGaussianProfile) {
  sim::ScannerProfile p = quiet();
  p.detection_threshold = 0;  // the same points with and without the profile
  const auto scene = parse(kFloorOnly);
  const auto flat = scanFrom(scene, p, {0, 0, 3}, {0, 0, 0}, 0.0);
  p.sensor.fan_falloff_rad = 0.3;
  const auto shaped = scanFrom(scene, p, {0, 0, 3}, {0, 0, 0}, 0.0);
  ASSERT_EQ(flat.points.size(), shaped.points.size());
  const sim::ScannerGeometry geometry(p);
  double worst = 0, smallest = 1;
  for (std::size_t i = 0; i < flat.points.size(); i += 997) {
    const auto &a = flat.points[i], &b = shaped.points[i];
    ASSERT_EQ(g(a), g(b));
    const double alpha = fanAngleOf(geometry, static_cast<int>(a.line), g(a));
    const double law = std::exp(-2 * std::pow(alpha / 0.3, 2));
    worst = std::max(worst, std::abs(b.intensity / a.intensity / law - 1));
    smallest = std::min(smallest, law);
  }
  EXPECT_LT(worst, 2e-3);    // linear interpolation between neighbouring fan rays, float storage
  EXPECT_LT(smallest, 0.3);  // the fan's ends were among the points compared
}

TEST(SensorEffects, MixedReturnsFillDepthEdgesWhereTheStripesOverlap) {
  // A low wide disc (3 cm step) and a tall one (50 cm) on the floor, seen from 3 m: the
  // stripes on both sides of the low step lie within two widths of each other in the image
  // (1866 px x 0.3 m x 0.03 m / 9 m^2 = 1.9 px), so rows there see one merged peak between the
  // two surfaces; at the tall step they are 40 px apart and no row mixes them.
  sim::ScannerProfile p = quiet();
  p.sensor.stripe_sigma_px = 1.2;
  for (const double height : {0.03, 0.5}) {
    const auto scene = parse(std::string(kFloorOnly) +
                             "supports:\n  - {position: [0, 0], height: " + std::to_string(height) +
                             ", diameter: 0.6}\n");
    const Eigen::Vector3d eye(0.4, 0.0, 3.0);
    const Eigen::Isometry3d T = sim::lookAtScanner(eye, {0, 0, 0});
    const auto plain = scanFrom(scene, p, eye, {0, 0, 0}, 0.0);
    p.sensor.mixed_returns = true;
    const auto mixed = scanFrom(scene, p, eye, {0, 0, 0}, 0.0);
    p.sensor.mixed_returns = false;
    double plain_worst = 0;
    for (const auto& q : plain.points) plain_worst = std::max(plain_worst, (xyz(q) - g(q)).norm());
    EXPECT_LT(plain_worst, 1e-4);
    int ghosts = 0, off_rim = 0, outside = 0;
    for (const auto& q : mixed.points) {
      const double error = (xyz(q) - g(q)).norm();
      if (error < 2e-3) continue;
      ++ghosts;
      const Eigen::Vector3d w = T * xyz(q);
      off_rim += std::abs(std::hypot(w.x(), w.y()) - 0.3) > 0.03;
      outside += w.z() < -0.005 || w.z() > height + 0.005;
    }
    std::printf("step %.2f m: %zu points, %zu with mixed returns, %d of them off the surfaces\n",
                height, plain.points.size(), mixed.points.size(), ghosts);
    EXPECT_GE(mixed.points.size(), plain.points.size());  // rows at edges are no longer dropped
    if (height < 0.1) {
      EXPECT_GT(ghosts, 20);  // mixed returns appear ...
      EXPECT_EQ(off_rim, 0);  // ... only at the disc's rim ...
      EXPECT_EQ(outside, 0);  // ... between the floor and the disc's top
    } else {
      EXPECT_LT(ghosts, 20);  // the stronger stripe alone: no point between the surfaces
    }
  }
}

TEST(SensorEffects, GlossyPvcLightsWhereItsMirrorReflectionLands) {
  // PVC reflecting a share F0 + (1 - F0) (1 - cos i)^5 like a mirror: second spots on the floor,
  // supports and other PVC. The detector sees each at its own image point, so the point made
  // from it lies on the camera ray of where the light landed (the row's centre, since a spot
  // is not interpolated), on the commanded sheet: far from the surface the label names.
  const auto structure =
      sim::loadScene(sourceDir() / "scenes" / "test-structure.yaml", sourceDir() / "models");
  const Eigen::Vector3d target = structure.structureBounds().center();
  const Eigen::Vector3d eye = target + Eigen::Vector3d(0.8, -2.75, 1.0);
  sim::ScannerProfile p = quiet();
  const auto matte = scanFrom(structure, p, eye, target, 0.0);
  p.sensor.pvc_specular = 0.01;
  const auto glossy = scanFrom(structure, p, eye, target, 0.0);
  const sim::ScannerGeometry geometry(p);
  auto brightest_pvc = [](const sim::Scan& scan) {
    double b = 0;
    for (const auto& q : scan.points)
      if (q.label >= 1 && q.label <= core::kLabelPipe) b = std::max<double>(b, q.intensity);
    return b;
  };
  int ghosts = 0, off_ray = 0, matte_ghosts = 0;
  for (const auto& q : matte.points) matte_ghosts += (xyz(q) - g(q)).norm() > 0.01;
  for (const auto& q : glossy.points) {
    if ((xyz(q) - g(q)).norm() < 0.01) continue;
    ++ghosts;
    const auto projection = geometry.project(g(q));
    ASSERT_TRUE(projection.has_value());
    const Eigen::Vector2d pixel(projection->pixel.x(), std::floor(projection->pixel.y()) + 0.5);
    const auto ray = geometry.cameraRay(pixel);
    ASSERT_TRUE(ray.has_value());
    const Eigen::Vector3d w = xyz(q) - ray->origin;
    off_ray += (w - w.dot(ray->direction) * ray->direction).norm() > 1e-4;
  }
  std::printf(
      "glossy PVC (F0 0.01): %d points from second bounces, %d off their camera ray; "
      "brightest PVC return %.3f (matte %.3f)\n",
      ghosts, off_ray, brightest_pvc(glossy), brightest_pvc(matte));
  EXPECT_EQ(matte_ghosts, 0);
  EXPECT_GT(ghosts, 50);
  EXPECT_EQ(off_ray, 0);
  EXPECT_GT(brightest_pvc(glossy), 1.05 * brightest_pvc(matte));  // highlights
}

TEST(SensorEffects, CalibratedDistortionIsRemovedAndAnErrorBendsTheFloorAsPredicted) {
  sim::ScannerProfile p = quiet();
  p.distortion = {-0.08, 0.01, 1e-4, -1e-4};
  const auto structure =
      sim::loadScene(sourceDir() / "scenes" / "test-structure.yaml", sourceDir() / "models");
  const Eigen::Vector3d target = structure.structureBounds().center();
  const Eigen::Vector3d eye = target + Eigen::Vector3d(0.8, -2.75, 1.0);
  const auto straight = scanFrom(structure, quiet(), eye, target, 0.0);
  const auto bent = scanFrom(structure, p, eye, target, 0.0);
  double worst = 0;
  for (const auto& q : bent.points) worst = std::max(worst, (xyz(q) - g(q)).norm());
  EXPECT_LT(worst, 1e-4);  // removed with the calibrated coefficients: on the true surface
  // A barrel lens shows more of the scene: never fewer points, at most a fifth more.
  EXPECT_GE(bent.points.size(), straight.points.size());
  EXPECT_LT(bent.points.size(), straight.points.size() * 6 / 5);

  // Uncorrected radial distortion k1 moves a column by fx k1 x r^2 (x, r normalised): on a
  // floor at 3 m that is a depth error of depthPerPixel times it, growing as r^3.
  sim::ScannerProfile q = quiet();
  q.distortion = {-0.05, 0, 0, 0};
  q.calib_distortion_error = {0.05, 0, 0, 0};  // the reconstruction believes there is none
  const auto scene = parse(kFloorOnly);
  const auto scan = scanFrom(scene, q, {0, 0, 3}, {0, 0, 0}, 0.0);
  const sim::ScannerGeometry geometry(q);
  double measured = 0, predicted = 0, centre = 0;
  int n = 0, nc = 0;
  for (const auto& pt : scan.points) {
    const auto proj = geometry.project(g(pt));
    if (!proj) continue;
    const double x = (proj->pixel.x() - q.cx_px) / q.fx_px,
                 y = (proj->pixel.y() - q.cy_px) / q.fy_px;
    if (std::abs(y) > 0.05) continue;
    if (std::abs(x) < 0.03) {
      centre += std::abs(pt.z - pt.gz);
      ++nc;
    }
    if (std::abs(x) < 0.3 || std::abs(x) > 0.4) continue;
    const double r2 = x * x + y * y;
    measured += std::abs(pt.z - pt.gz);
    predicted += depthPerPixel(q, pt.gz) * std::abs(q.fx_px * -0.05 * x * r2);
    ++n;
  }
  ASSERT_GT(n, 1000);
  std::printf("uncorrected k1 -0.05 at x 0.3 to 0.4: depth error %.2f mm, predicted %.2f mm\n",
              measured / n * 1e3, predicted / n * 1e3);
  // First order in k1 and paraxial (f_water, the row's shift neglected): 20 %.
  EXPECT_NEAR(measured / n, predicted / n, 0.2 * predicted / n);
  EXPECT_LT(centre / nc, 0.02 * predicted / n);
}

// Effect 7b: a vertical support (a tessellated cylinder, 12.9-degree facets at this size)
// seen from the side, noiseless. The return law albedo |n . d| exp(-2 c R) / R^2 with the true
// cylinder's normal n (horizontal, away from the axis) and the light's direction d (the fan ray
// through the point) predicts every point's intensity; facet normals miss it by up to
// tan(incidence) x 6.4 degrees, smooth normals only by the interpolation between fan rays.
TEST(SensorEffects, SmoothNormalsShadeATessellatedCylinderAsTheCylinder) {
  const auto scene = parse(std::string(kFloorOnly) +
                           "supports:\n  - {position: [0, 0], height: 1.0, diameter: 0.3}\n");
  const Eigen::Vector3d eye(0.3, -2.5, 0.6), target(0, 0, 0.5);
  const Eigen::Isometry3d T = sim::lookAtScanner(eye, target);
  sim::ScannerProfile p = quiet();
  const sim::ScannerGeometry geometry(p);
  auto worst_error = [&](const sim::Scan& scan, double& rms) {
    double worst = 0, sum2 = 0;
    int n = 0;
    for (std::size_t k = 0; k < scan.points.size(); k += 7) {
      const auto& q = scan.points[k];
      if (q.label != core::kLabelSupport) continue;
      const Eigen::Vector3d w = T * g(q);
      if (w.z() < 0.1 || w.z() > 0.9) continue;  // the side, away from the ends
      const Eigen::Vector3d n_w = Eigen::Vector3d(w.x(), w.y(), 0).normalized();
      const auto ray = geometry.laserRay(p.mirrorAngle(static_cast<int>(q.line)),
                                         fanAngleOf(geometry, static_cast<int>(q.line), g(q)));
      const Eigen::Vector3d n_s = T.linear().transpose() * n_w;
      const double R = (g(q) - ray->origin).norm();
      const double cos_i = std::abs(n_s.dot(ray->direction));
      if (cos_i < 0.2) continue;  // grazing: the law's slope is steepest there
      const double law = p.albedo_support * cos_i * std::exp(-2 * 0.2 * R) / (R * R);
      const double e = q.intensity / law - 1;
      worst = std::max(worst, std::abs(e));
      sum2 += e * e;
      ++n;
    }
    EXPECT_GT(n, 200);
    rms = std::sqrt(sum2 / n);
    return worst;
  };
  double facet_rms = 0, smooth_rms = 0;
  const double facet = worst_error(scanFrom(scene, p, eye, target, 0.0), facet_rms);
  p.sensor.smooth_normals_rad = 30 * M_PI / 180;
  const double smooth = worst_error(scanFrom(scene, p, eye, target, 0.0), smooth_rms);
  std::printf(
      "cylinder's returns against the law: facet normals %.2f %% rms (worst %.1f %%), "
      "smooth %.2g %% rms (worst %.2g %%)\n",
      100 * facet_rms, 100 * facet, 100 * smooth_rms, 100 * smooth);
  EXPECT_GT(facet, 0.03);  // facets show
  EXPECT_LT(smooth, 0.01);
  EXPECT_LT(smooth_rms, facet_rms / 5);
}

TEST(SensorEffects, RealisticProfileHasThePapersNoiseAndTheSameBytesWithAnyThreads) {
  const auto p = sim::loadProfile(sourceDir() / "sim" / "profiles" / "realistic.yaml");
  const auto scene = parse(kFloorOnly);
  const Stats s = depthStats(centralFloor(scanFrom(scene, p, {0, 0, 3}, {0, 0, 0}, 1.0)));
  std::printf("realistic profile: depth noise at 3 m %.2f mm (the paper's scanner 6.25 mm)\n",
              s.std * 1e3);
  EXPECT_GT(s.std, 0.004);
  EXPECT_LT(s.std, 0.009);
  const auto structure =
      sim::loadScene(sourceDir() / "scenes" / "test-structure.yaml", sourceDir() / "models");
  EXPECT_TRUE(sameBytesWithAnyThreads(structure, p));
}

}  // namespace
}  // namespace pipescan::test
