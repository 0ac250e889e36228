#include "pipescan/sim/scanner/SensorEffects.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace pipescan::sim {
namespace {

// A surface nearly parallel to the sheet lights a band of unbounded width; beyond 1 / 0.05
// (a sheet meeting the surface at under 3 degrees) the stripe is too faint to matter anyway.
constexpr double kMinSheetSine = 0.05;

}  // namespace

double stripeSigmaPx(const SensorEffects& e, const Eigen::Vector3d& sheet_normal,
                     const Eigen::Vector3d& surface_normal, const Eigen::Vector3d& view,
                     double px_per_m) {
  if (!(e.sheet_thickness_m > 0.0)) return e.stripe_sigma_px;
  // The sheet |n_s . (x - x0)| < t / 2 cuts a plane of normal n in a band of width
  // t / sin(gamma), gamma the angle between the two normals, across the direction d in the
  // plane perpendicular to the cut; the camera sees d foreshortened by its angle to the view.
  const double c = std::clamp(sheet_normal.dot(surface_normal), -1.0, 1.0);
  const double sin_gamma = std::max(std::sqrt(1.0 - c * c), kMinSheetSine);
  Eigen::Vector3d d = sheet_normal - c * surface_normal;
  const double dn = d.norm();
  const double across_view =
      dn > 1e-12 ? std::sqrt(std::max(0.0, 1.0 - std::pow((d / dn).dot(view), 2))) : 1.0;
  // A 1/e^2 full width of 4 standard deviations.
  const double band_px = 0.25 * e.sheet_thickness_m / sin_gamma * across_view * px_per_m;
  return std::sqrt(e.stripe_sigma_px * e.stripe_sigma_px + band_px * band_px);
}

double stripeInformation(double amplitude, double sigma_px, double saturation) {
  // Slopes of A exp(-x^2 / (2 s^2)): sum over pixels ~ integral of A^2 x^2 / s^4 exp(-x^2 / s^2)
  // = (2 A^2 / s) * integral from a to infinity of t^2 exp(-t^2) dt, with a = 0 unclipped and
  // a = h / s where the plateau of a clipped stripe ends (h = s sqrt(2 ln(A / A_sat))):
  // that integral is sqrt(pi) / 4 erfc(a) + a / 2 exp(-a^2).
  constexpr double kUnclipped = 0.44311346272637900682;  // sqrt(pi) / 4
  if (!(saturation > 0.0 && amplitude > saturation))
    return 2.0 * amplitude * amplitude / sigma_px * kUnclipped;
  const double a = std::sqrt(2.0 * std::log(amplitude / saturation));
  const double tail = kUnclipped * std::erfc(a) + 0.5 * a * std::exp(-a * a);
  return 2.0 * amplitude * amplitude / sigma_px * tail;
}

double signalSigmaPx(double amplitude, double sigma_px, double saturation, double noise_floor) {
  if (!(noise_floor > 0.0)) return 0.0;
  const double info = stripeInformation(amplitude, sigma_px, saturation);
  return info > 0.0 ? noise_floor / std::sqrt(info) : std::numeric_limits<double>::infinity();
}

double speckleSigmaPx(const SensorEffects& e) {
  return e.speckle_contrast * e.wavelength_m * e.f_number / (M_PI * e.pixel_pitch_m);
}

double standardNormalCdf(double x) {
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

double detectionProbability(double amplitude, double threshold, double noise) {
  if (!(noise > 0.0)) return amplitude >= threshold ? 1.0 : 0.0;
  // Beyond 9 standard deviations the probability is 1 to within 1e-19, below a double's step.
  if (amplitude - threshold > 9.0 * noise) return 1.0;
  return standardNormalCdf((amplitude - threshold) / noise);
}

double fanProfile(const SensorEffects& e, double alpha_rad) {
  if (!(e.fan_falloff_rad > 0.0)) return 1.0;
  const double r = alpha_rad / e.fan_falloff_rad;
  return std::exp(-2.0 * r * r);
}

Eigen::Vector2d distortNormalized(const std::array<double, 4>& k, const Eigen::Vector2d& x) {
  const double r2 = x.squaredNorm();
  const double radial = 1.0 + r2 * (k[0] + r2 * k[1]);
  const double xy = x.x() * x.y();
  return {x.x() * radial + 2.0 * k[2] * xy + k[3] * (r2 + 2.0 * x.x() * x.x()),
          x.y() * radial + k[2] * (r2 + 2.0 * x.y() * x.y()) + 2.0 * k[3] * xy};
}

Eigen::Vector2d undistortNormalized(const std::array<double, 4>& k, const Eigen::Vector2d& x_d) {
  // Newton on distort(x) = x_d from x_d itself, with the distortion's analytic Jacobian: three
  // or four steps where the fixed-point iteration needs twenty.
  Eigen::Vector2d x = x_d;
  for (int i = 0; i < 30; ++i) {
    const double r2 = x.squaredNorm();
    const double radial = 1.0 + r2 * (k[0] + r2 * k[1]);
    const double dradial = 2.0 * k[0] + 4.0 * k[1] * r2;  // d radial / dx = dradial x
    const Eigen::Vector2d f = distortNormalized(k, x) - x_d;
    Eigen::Matrix2d J;
    J(0, 0) = radial + x.x() * dradial * x.x() + 2.0 * k[2] * x.y() + 6.0 * k[3] * x.x();
    J(0, 1) = x.x() * dradial * x.y() + 2.0 * k[2] * x.x() + 2.0 * k[3] * x.y();
    J(1, 0) = x.y() * dradial * x.x() + 2.0 * k[2] * x.x() + 2.0 * k[3] * x.y();
    J(1, 1) = radial + x.y() * dradial * x.y() + 6.0 * k[2] * x.y() + 2.0 * k[3] * x.x();
    const double det = J.determinant();
    if (!(det > 0.0)) break;  // the lens folds the image over here: no inverse
    const Eigen::Vector2d step = J.inverse() * f;
    x -= step;
    if (step.squaredNorm() < 1e-26) return x;
  }
  return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
}

}  // namespace pipescan::sim
