#pragma once

#include <Eigen/Core>
#include <array>

namespace pipescan::sim {

/// The sensor effects beyond the scanner's geometry (sim/README.md, "Sensor effects"), each
/// switched by its own field of the profile's `sensor:` section and off at its default: with
/// every field at its default a scan is the same, bit for bit, as without them.
///
/// Intensities are the return strength of the geometric model (albedo cos(incidence)
/// exp(-2 c R) / R^2, docs/scanner-model.md §4.5); a stripe's peak amplitude in the image is its
/// intensity times stripe_sigma_px over the stripe's actual width (the light of a wider stripe
/// spreads over more pixels).
struct SensorEffects {
  // 1. Peak noise that follows the signal, and detection as a probability.
  double noise_floor = 0.0;  ///< camera noise per pixel, as an intensity (SNR 1); 0: off
  // 3. The laser line's width and the fan's profile.
  double stripe_sigma_px = 1.0;    ///< Gaussian std of the stripe's image on a surface square to
                                   ///< the sheet (optics and line width), pixels
  double sheet_thickness_m = 0.0;  ///< 1/e^2 full thickness of the laser sheet (the stripe
                                   ///< widens on oblique surfaces); 0: a thin sheet
  double fan_falloff_rad = 0.0;    ///< 1/e^2 half angle of the fan's Gaussian intensity profile
                                   ///< (in air, like the fan's angles); 0: flat
  bool mixed_returns = false;      ///< rows across a depth edge see both surfaces (one merged
                                   ///< peak where the two stripes overlap)
  // 4. Exposure.
  double saturation = 0.0;  ///< intensity that fills a pixel (dynamic range: saturation /
                            ///< noise_floor); 0: never saturates
  // 5. PVC's glossy part: a specular lobe and second bounces.
  double pvc_specular = 0.0;  ///< F0: share of the light PVC (objects, pipes) reflects as a
                              ///< mirror at normal incidence (Schlick: more at grazing); 0: matte
  double pvc_gloss = 50.0;    ///< Phong exponent of that lobe (larger: a tighter highlight)
  // 2. Speckle (Dorsch, Hausler and Herrmann 1994).
  double speckle_contrast = 0.0;  ///< C: 1 for fully developed speckle; 0: off
  double wavelength_m = 532e-9;   ///< laser wavelength in air
  double f_number = 4.0;          ///< the camera lens's working f-number
  double pixel_pitch_m = 5.5e-6;  ///< the camera's pixel size
  // 7b. Shading normals.
  double smooth_normals_rad = 0.0;  ///< facets meeting at less than this share their normals at
                                    ///< the corners (interpolated over each facet): curved
                                    ///< meshes shade as the surfaces they tessellate; 0: off

  bool signalNoise() const { return noise_floor > 0.0; }
  bool speckle() const { return speckle_contrast > 0.0; }
  bool smoothNormals() const { return smooth_normals_rad > 0.0; }
  /// Any effect on the stripe's width, amplitude or noise.
  bool stripeModel() const {
    return signalNoise() || speckle() || sheet_thickness_m > 0.0 || mixed_returns ||
           saturation > 0.0 || pvc_specular > 0.0;
  }
};

/// The stripe's image width (Gaussian std, pixels) where the sheet meets a surface: the
/// optics' stripe_sigma_px and the band the sheet lights on the surface, seen by the camera.
/// `sheet_normal`, `surface_normal` and `view` (from the camera to the spot) are unit vectors
/// in one frame; `px_per_m` is the image scale at the spot.
double stripeSigmaPx(const SensorEffects& e, const Eigen::Vector3d& sheet_normal,
                     const Eigen::Vector3d& surface_normal, const Eigen::Vector3d& view,
                     double px_per_m);

/// Fisher information on a stripe's position (1 / pixel^2 per unit noise variance) of a
/// Gaussian stripe of amplitude `amplitude` and std `sigma_px`, clipped at `saturation`
/// (0: never): the sum of the squared slopes over the pixels, where a saturated pixel has none.
double stripeInformation(double amplitude, double sigma_px, double saturation);

/// Std of the stripe's measured position (pixels) from camera noise `noise_floor` per pixel:
/// the Cramer-Rao bound 1 / sqrt(information / noise^2); for an unclipped stripe
/// noise / amplitude * sqrt(2 sigma / sqrt(pi)).
double signalSigmaPx(double amplitude, double sigma_px, double saturation, double noise_floor);

/// Speckle-limited std of the stripe's position in the image (pixels): C lambda F# / (pi p),
/// Dorsch et al.'s C lambda / (2 pi sin u) on the image side, where sin u = 1 / (2 F#).
double speckleSigmaPx(const SensorEffects& e);

/// Phi(x), the standard normal distribution function.
double standardNormalCdf(double x);

/// Probability that a peak of amplitude `amplitude` is found above `threshold` when the camera
/// adds Gaussian noise of std `noise` (a hard cut when noise is 0).
double detectionProbability(double amplitude, double threshold, double noise);

/// The fan's relative intensity at fan angle alpha (air): exp(-2 (alpha / falloff)^2), 1 when
/// the falloff is 0.
double fanProfile(const SensorEffects& e, double alpha_rad);

/// Brown-Conrady lens distortion of normalised image coordinates ((u - cx) / fx, (v - cy) / fy):
/// k = (k1, k2, p1, p2).
Eigen::Vector2d distortNormalized(const std::array<double, 4>& k, const Eigen::Vector2d& x);
/// Its inverse (Newton's method, to 1e-13), or NaN where it does not settle (the lens folds the
/// image over there).
Eigen::Vector2d undistortNormalized(const std::array<double, 4>& k, const Eigen::Vector2d& x_d);

}  // namespace pipescan::sim
