#include "pipescan/sim/scanner/WaterScattering.hpp"

#include <cmath>
#include <limits>

#include "ScanKernels.hpp"

namespace pipescan::sim {

double henyeyGreenstein(double g, double cos_theta) {
  const double d = 1.0 + g * g - 2.0 * g * cos_theta;
  return (1.0 - g * g) / (4.0 * M_PI * d * std::sqrt(d));
}

double forwardShare(double g) {
  // The integral of 2 pi p sin(theta) from cos = 0 to 1: (1 - g^2) / (2 g) [(1 + g^2 - 2 g
  // cos)^-1/2] between the limits.
  if (std::abs(g) < 1e-9) return 0.5;
  return (1.0 - g * g) / (2.0 * g) * (1.0 / (1.0 - g) - 1.0 / std::sqrt(1.0 + g * g));
}

double lambertSphere(double phase_angle_rad) {
  const double a = phase_angle_rad;
  return 2.0 / (3.0 * M_PI * M_PI) * (std::sin(a) + (M_PI - a) * std::cos(a));
}

double glowIntensity(double beta_per_m_sr, double stripe_sigma_px, double path_per_px_m,
                     double camera_range_m, double transmission) {
  // The pixel's light over the light of a white Lambertian spot at unit range (pi / (P A) per
  // watt), times the stripe's spread (its peak carries 1 / (sqrt(2 pi) sigma0) of a row's light).
  return std::sqrt(2.0 * M_PI) * stripe_sigma_px * M_PI * beta_per_m_sr * path_per_px_m *
         transmission / (camera_range_m * camera_range_m);
}

double particleIntensity(double sheet_share, double phase_angle_rad, double stripe_sigma_px,
                         double camera_range_m, double transmission) {
  return M_PI * kParticleAlbedo * sheet_share * lambertSphere(phase_angle_rad) * transmission /
         (camera_range_m * camera_range_m * std::sqrt(2.0 * M_PI) * stripe_sigma_px);
}

Halo forwardHalo(const Water& w, double path_m, double px_per_rad, double stripe_sigma_px) {
  const double tau = forwardShare(w.scattering_asymmetry) * w.scattering_per_m * path_m;
  if (!(tau > 0.0)) return {};
  // Mean square angle over the scattered light only (the unscattered light has none).
  const double mean_square =
      w.forward_scatter_rad * w.forward_scatter_rad * tau / 3.0 / -std::expm1(-tau);
  Halo h;
  h.sigma_px = std::sqrt(mean_square) * px_per_rad;
  // Light per row: exp(tau) - 1 times the stripe's; a peak of that over its wider Gaussian.
  h.peak_share = std::expm1(tau) * stripe_sigma_px / std::hypot(h.sigma_px, stripe_sigma_px);
  return h;
}

namespace {
constexpr double kHaloStepM = 0.01;
}  // namespace

HaloTable::HaloTable(const Water& w, double px_per_rad, double stripe_sigma_px, double max_path_m)
    : water_(w), px_per_rad_(px_per_rad), sigma0_(stripe_sigma_px) {
  if (!(w.scattering_per_m > 0.0)) return;
  const auto n = static_cast<std::size_t>(std::ceil(max_path_m / kHaloStepM)) + 1;
  share_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    share_[i] = forwardHalo(w, i * kHaloStepM, px_per_rad, stripe_sigma_px).peak_share;
}

double HaloTable::peakShare(double path_m) const {
  if (share_.empty() || !(path_m > 0.0)) return 0.0;
  const double x = path_m / kHaloStepM;
  const auto i = static_cast<std::size_t>(x);
  if (i + 1 >= share_.size()) return forwardHalo(water_, path_m, px_per_rad_, sigma0_).peak_share;
  const double w = x - static_cast<double>(i);
  return share_[i] + w * (share_[i + 1] - share_[i]);
}

double peakShiftPx(double slope_per_px, double sigma_px, double amplitude) {
  // x = (s sigma^2 / A) exp(x^2 / (2 sigma^2)): a contraction near 0 while the peak stands.
  const double r = slope_per_px * sigma_px / amplitude;
  if (!(std::abs(r) <= std::exp(-0.5))) return std::numeric_limits<double>::quiet_NaN();
  // Its series y = r + r^3 / 2 + ...: below 1e-5 the first term is exact to 1e-10 relative.
  if (std::abs(r) < 1e-5) return r * sigma_px;
  // In units of sigma: y = r exp(y^2 / 2), by Newton on f(y) = y exp(-y^2 / 2) - r from 0.
  double y = r;
  for (int i = 0; i < 60; ++i) {
    const double e = std::exp(-0.5 * y * y);
    const double f = y * e - r, df = (1.0 - y * y) * e;
    if (!(df > 1e-12)) break;
    const double step = f / df;
    y -= step;
    if (std::abs(step) < 1e-14) break;
  }
  return y * sigma_px;
}

Glow glowAt(const Water& w, double stripe_sigma_px, double px_per_rad, const Eigen::Vector3d& X_S,
            const Eigen::Vector3d& d_S, double t, double fan_gain) {
  Glow out;
  const double r = X_S.norm(), z = X_S.z();
  // The column moves along the ray by du/dt = f q / z^2, q = d_x z - x d_z (constant along it).
  const double q = d_S.x() * X_S.z() - X_S.x() * d_S.z();
  if (!(w.scattering_per_m > 0.0) || !(r > 0.0) || !(z > 0.0) || !(std::abs(q) > 1e-12)) return out;
  const double du_dt = px_per_rad * q / (z * z);
  const double mu = -d_S.dot(X_S) / r;  // cos of the scattering angle, toward the camera
  const double g = w.scattering_asymmetry;
  const double beta = w.scattering_per_m * henyeyGreenstein(g, mu);
  out.intensity = glowIntensity(beta, stripe_sigma_px, 1.0 / std::abs(du_dt), r,
                                std::exp(-w.attenuation_per_m * (t + r))) *
                  fan_gain;
  // d ln(glow) / dt: dmu/dt = -(1 - mu^2) / r with d ln p / d mu = 3 g / (1 + g^2 - 2 g mu);
  // d(t + r)/dt = 1 - mu; d ln(z^2 / r^2) / dt = 2 d_z / z + 2 mu / r.
  const double dlog_dt = 3.0 * g / (1.0 + g * g - 2.0 * g * mu) * (-(1.0 - mu * mu) / r) -
                         w.attenuation_per_m * (1.0 - mu) + 2.0 * d_S.z() / z + 2.0 * mu / r;
  out.slope_per_px = out.intensity * dlog_dt / du_dt;
  return out;
}

void glowMany(const Water& w, double stripe_sigma_px, double px_per_rad, const Eigen::Vector3d* X_S,
              const Eigen::Vector3d* d_S, const double* t, const double* fan_gain, std::size_t n,
              double* intensity, double* slope_per_px, GlowScratch& s) {
  for (auto* v : {&s.r, &s.z, &s.q, &s.mu, &s.dz, &s.exponent, &s.transmission}) v->resize(n);
  // glowAt's steps, split where the exponential is taken for all points at once.
  for (std::size_t j = 0; j < n; ++j) {
    const Eigen::Vector3d& X = X_S[j];
    const Eigen::Vector3d& d = d_S[j];
    s.r[j] = X.norm();
    s.z[j] = X.z();
    s.q[j] = d.x() * X.z() - X.x() * d.z();
    s.mu[j] = -d.dot(X) / s.r[j];
    s.dz[j] = d.z();
    s.exponent[j] = -w.attenuation_per_m * (t[j] + s.r[j]);
  }
  kernels::exponential(s.exponent.data(), n, s.transmission.data());
  // Without branches, so that the loop vectorises: points glowAt refuses get 0.
  const double g = w.scattering_asymmetry, b = w.scattering_per_m, c = w.attenuation_per_m;
  const double hg_scale = (1.0 - g * g) / (4.0 * M_PI),
               glow_scale = std::sqrt(2.0 * M_PI) * stripe_sigma_px * M_PI * b;
  for (std::size_t j = 0; j < n; ++j) {
    const double r = s.r[j], z = s.z[j], q = s.q[j], mu = s.mu[j];
    const bool ok = r > 0.0 && z > 0.0 && std::abs(q) > 1e-12;
    const double rs = ok ? r : 1.0, zs = ok ? z : 1.0, qs = ok ? q : 1.0;
    const double d = 1.0 + g * g - 2.0 * g * mu;
    const double phase = hg_scale / (d * std::sqrt(d));  // henyeyGreenstein
    const double du_dt = px_per_rad * qs / (zs * zs);
    // glowIntensity with the length of ray 1 / |du/dt|
    const double glow =
        glow_scale * phase / std::abs(du_dt) * s.transmission[j] / (rs * rs) * fan_gain[j];
    const double dlog_dt =
        3.0 * g / d * (-(1.0 - mu * mu) / rs) - c * (1.0 - mu) + 2.0 * s.dz[j] / zs + 2.0 * mu / rs;
    intensity[j] = ok ? glow : 0.0;
    slope_per_px[j] = ok ? glow * dlog_dt / du_dt : 0.0;
  }
}

}  // namespace pipescan::sim
