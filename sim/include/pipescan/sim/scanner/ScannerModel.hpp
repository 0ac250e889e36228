#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/sim/scanner/Refraction.hpp"
#include "pipescan/sim/scanner/ScannerProfile.hpp"

namespace pipescan::sim {
namespace kernels {
struct Image;
struct Sheet;
}  // namespace kernels

/// The scanner's optics in its own frame S: laser fan rays through the laser port, the
/// refractive projection of a water point into the camera, and the back-projection of a pixel.
class ScannerGeometry {
 public:
  explicit ScannerGeometry(const ScannerProfile& profile);

  /// Water ray of the fan ray at fan angle alpha, mirror angle theta (docs/scanner-model.md
  /// §4.2-3).
  std::optional<WaterRay> laserRay(double mirror_angle_rad, double alpha_rad) const;
  /// The same from the line's central direction (profile().laserCentral), computed once a line.
  std::optional<WaterRay> laserRayFromCentral(const Eigen::Vector3d& central,
                                              double alpha_rad) const;
  /// Unit direction (air) of the fan ray of tangent tan_alpha on the line whose central
  /// direction is `central`.
  Eigen::Vector3d fanDirection(const Eigen::Vector3d& central, double tan_alpha) const;
  /// fanDirection as weights (of the central direction, of the fan axis), the same on every
  /// line: a fan's tangents repeat every line.
  std::vector<Eigen::Vector2d> fanWeights(const std::vector<double>& tan_alpha) const;
  /// A line's fan at once, in the frame T_frame_scanner leads to and in float (as Embree takes
  /// rays): the water rays of the given fanWeights, all zero where the port reflects the ray
  /// totally.
  void laserFan(const Eigen::Vector3d& central, const Eigen::Vector2d* weights, std::size_t n,
                const Eigen::Isometry3d& T_frame_scanner, Eigen::Vector3f* origins,
                Eigen::Vector3f* directions) const;

  struct Projection {
    Eigen::Vector2d pixel;        ///< (u, v): column, row; pixel centres at i + 0.5
    Eigen::Vector3d outer_point;  ///< where the camera path leaves the water (port face)
  };
  /// Refractive projection of a water point; empty when it is behind the port or off the image.
  std::optional<Projection> project(const Eigen::Vector3d& X_S) const;
  /// project() for n points at once (solved together): pixels[i] and outer_points[i] where
  /// ok[i] is 1.
  void projectMany(const Eigen::Vector3d* X_S, std::size_t n, Eigen::Vector2d* pixels,
                   Eigen::Vector3d* outer_points, std::uint8_t* ok) const;
  /// The water ray a pixel sees (back-projection through the camera port).
  std::optional<WaterRay> cameraRay(const Eigen::Vector2d& pixel) const;

  const ScannerProfile& profile() const { return profile_; }
  const PortOptics& laserOptics() const { return laser_optics_; }
  const PortOptics& cameraOptics() const { return camera_optics_; }
  /// Unit direction along which the fan spreads (the mirror axis).
  const Eigen::Vector3d& fanAxis() const { return fan_axis_; }
  /// The camera and one line's laser sheet as the vectorised kernels take them
  /// (sim/src/ScanKernels.hpp; the sheet's max_tan is left at its default).
  kernels::Image kernelImage() const;
  kernels::Sheet kernelSheet(const Eigen::Vector3d& central) const;

 private:
  Eigen::Vector3d pixelDirection(const Eigen::Vector2d& pixel) const;  // unit, in air

  ScannerProfile profile_;
  Eigen::Vector3d fan_axis_;
  PortOptics laser_optics_, camera_optics_;
};

/// How measured (pixel, mirror angle) pairs become 3D points.
enum class ReconstructionModel {
  kExact,    ///< ray-based through the ports (the default)
  kPinhole,  ///< pinhole camera and one planar sheet per line, fitted underwater
};
/// "exact" or "pinhole".
const char* reconstructionName(ReconstructionModel model);
/// Throws core::InputError when `name` is neither.
ReconstructionModel parseReconstruction(const std::string& name);

class Reconstructor {
 public:
  virtual ~Reconstructor() = default;
  /// The 3D point (scanner frame) measured at `pixel` on line `line` (mirror angle as commanded).
  /// `guess_tan_alpha`, when finite, is where the exact model's search for the fan angle
  /// starts (its tangent); the result does not depend on it, only the search's length does.
  std::optional<Eigen::Vector3d> reconstruct(const Eigen::Vector2d& pixel, int line,
                                             double guess_tan_alpha = std::nan("")) const;
  /// reconstruct() for n pixels of one line at once (out[i] for pixels[i]; `guesses` may be
  /// null).
  virtual void reconstructMany(const Eigen::Vector2d* pixels, const double* guesses, std::size_t n,
                               int line, std::optional<Eigen::Vector3d>* out) const = 0;
};

/// What the scanner's software believes: the profile with its calibration errors applied.
ScannerProfile believedProfile(const ScannerProfile& profile);

/// Builds the reconstruction; the pinhole model is calibrated here by least squares against
/// the exact model over the working range (`min_range_m` to `max_range_m`).
std::unique_ptr<Reconstructor> makeReconstructor(ReconstructionModel model,
                                                 const ScannerProfile& believed,
                                                 double min_range_m = 2.0,
                                                 double max_range_m = 3.5);

/// The fitted pinhole calibration (for reports and tests).
struct PinholeCalibration {
  double fx_px = 0, fy_px = 0;          ///< effective underwater focal lengths
  double center_z_m = 0;                ///< effective projection centre on the optical axis
  std::vector<Eigen::Vector4d> planes;  ///< per line: n (unit) and d with n . x = d
  double rms_px = 0;                    ///< residual of the camera fit
};
PinholeCalibration calibratePinhole(const ScannerGeometry& geometry, double min_range_m,
                                    double max_range_m);

}  // namespace pipescan::sim
