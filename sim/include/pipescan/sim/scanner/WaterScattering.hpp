#pragma once

// Sensor effect 6, the water's scattering (sim/README.md "Sensor effects"): the laws, as plain
// functions the scanner calls and the tests check. Intensities are in the scanner's units
// (SensorEffects.hpp): a stripe's peak in the image is its intensity at stripe_sigma_px.

#include <Eigen/Core>
#include <vector>

#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::sim {

/// Henyey-Greenstein phase function, per steradian, at a scattering angle of cosine cos_theta:
/// (1 - g^2) / (4 pi (1 + g^2 - 2 g cos_theta)^1.5). It integrates to 1 over the sphere.
double henyeyGreenstein(double g, double cos_theta);

/// Share of the scattered light that goes on forward (scattering angle under 90 degrees).
double forwardShare(double g);

/// Lambert sphere's phase law: the radiant intensity (per steradian) a diffuse sphere sends at
/// phase angle alpha (0: back toward the light), per unit of albedo x irradiance x cross-section:
/// 2 / (3 pi^2) (sin alpha + (pi - alpha) cos alpha). It integrates to 1 over the sphere.
double lambertSphere(double phase_angle_rad);

/// The glow of the lit water in one pixel (single scattering), as an intensity: a pixel sees
/// the length `path_per_px_m` of the laser's path, which scatters beta = b p(theta) toward it
/// from `camera_range_m` away; `transmission` is exp(-c (laser path + camera path)):
/// sqrt(2 pi) sigma0 pi beta path_per_px transmission / camera_range^2.
double glowIntensity(double beta_per_m_sr, double stripe_sigma_px, double path_per_px_m,
                     double camera_range_m, double transmission);

/// A particle in the sheet, as a peak intensity: it intercepts `sheet_share` of the light of
/// its fan ray (its cross-section over the fan ray's beam there), reflects it as a Lambert
/// sphere of albedo kParticleAlbedo, and its image is a spot of stripe_sigma_px:
/// pi albedo share Phi(alpha) transmission / (camera_range^2 sqrt(2 pi) sigma0).
double particleIntensity(double sheet_share, double phase_angle_rad, double stripe_sigma_px,
                         double camera_range_m, double transmission);
/// Marine snow's albedo (diffuse, organic aggregates).
inline constexpr double kParticleAlbedo = 0.3;

/// The halo forward scattering puts around the stripe over a water path of `path_m` (laser and
/// camera paths together). The beam attenuation c counts scattered light as lost; the share
/// of it scattered forward, by small angles, still reaches the camera, spread: of
/// exp(F b L) - 1 times the direct light, with an rms angle from small-angle (Fermi-Eyges)
/// theory of phi sqrt(F b L / 3 / (1 - exp(-F b L))) (phi / sqrt(3) for one scattering;
/// phi sqrt(F b L / 3) for many), phi the water's forward_scatter_rad.
struct Halo {
  double sigma_px = 0;    ///< Gaussian std of the halo in the image, pixels
  double peak_share = 0;  ///< its peak over the direct stripe's intensity (a pedestal)
};
Halo forwardHalo(const Water& w, double path_m, double px_per_rad, double stripe_sigma_px);

/// forwardHalo's peak share tabulated over water paths 0 to max_path_m in 1 cm steps and
/// interpolated linearly (within 0.1 % of it: it is smooth in the path), for the
/// scanner's every spot; beyond max_path_m, the law itself.
class HaloTable {
 public:
  HaloTable(const Water& w, double px_per_rad, double stripe_sigma_px, double max_path_m);
  double peakShare(double path_m) const;

 private:
  Water water_;
  double px_per_rad_, sigma0_;
  std::vector<double> share_;  // at 0, 1 cm, 2 cm, ...
};

/// Where the maximum of a Gaussian peak of amplitude A and std sigma on a background of slope
/// s (per pixel) lies, from the peak's centre: the root of A x / sigma^2 exp(-x^2 / (2 sigma^2))
/// = s nearest 0 (about s sigma^2 / A); NaN where the slope swamps the peak (no maximum,
/// |s| sigma / A > exp(-1/2)).
double peakShiftPx(double slope_per_px, double sigma_px, double amplitude);

/// The glow of the lit water in the pixel where a fan ray meets a point X (scanner frame, the
/// camera at its origin) after a water path t along unit direction d, and its slope along the
/// image row there: glowIntensity with the length of ray a pixel column sees, dt/du = z^2 /
/// (f |d_x z - x d_z|) for a pinhole of focal length f in water (u = f x / z). Along a ray that
/// length grows as z^2 and the camera's collection falls as 1 / r^2: the glow changes only
/// through the phase function, the attenuation and (z / r)^2.
struct Glow {
  double intensity = 0;
  double slope_per_px = 0;  ///< d intensity / d column
};
Glow glowAt(const Water& water, double stripe_sigma_px, double px_per_rad,
            const Eigen::Vector3d& X_S, const Eigen::Vector3d& d_S, double t, double fan_gain);

/// glowAt for n points at once (the scanner's every stripe), its exponentials vectorised: the
/// same law, within 1e-12 of glowAt (relative). `scratch` holds the working arrays.
struct GlowScratch {
  std::vector<double> r, z, q, mu, dz, exponent, transmission;
};
void glowMany(const Water& water, double stripe_sigma_px, double px_per_rad,
              const Eigen::Vector3d* X_S, const Eigen::Vector3d* d_S, const double* t,
              const double* fan_gain, std::size_t n, double* intensity, double* slope_per_px,
              GlowScratch& scratch);

}  // namespace pipescan::sim
