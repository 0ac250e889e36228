#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "pipescan/sim/scanner/Refraction.hpp"
#include "pipescan/sim/scanner/SensorEffects.hpp"

namespace pipescan::sim {

/// The galvanometer laser-triangulation scanner (docs/scanner-model.md). Scanner frame S: origin at
/// the camera's optical centre, z along the optical axis, x along image columns, y along rows.
/// Defaults reproduce the paper's device (§5.1): 0.5 Hz, 400 lines, about 1000 points per
/// line, about 4.5 mm between lines at 3 m, working range 2 to 3.5 m.
struct ScannerProfile {
  // Timing
  int lines = 400;            ///< laser lines (camera images) per scan
  double scan_rate_hz = 0.5;  ///< scans per second; a line lasts 1 / (rate * lines) s

  // Camera (pinhole in air, behind the camera port)
  int width_px = 1280;    ///< image columns
  int height_px = 1000;   ///< image rows: one stripe peak per row, so points per line
  double fx_px = 1400.0;  ///< focal length along columns, pixels
  double fy_px = 1400.0;  ///< focal length along rows, pixels
  double cx_px = 640.0;   ///< principal point, columns (pixel centres at i + 0.5)
  double cy_px = 500.0;   ///< principal point, rows
  /// Brown-Conrady lens distortion (k1, k2, p1, p2) of normalised image coordinates; the
  /// reconstruction removes it with the calibrated coefficients (distortion plus its error).
  std::array<double, 4> distortion{0.0, 0.0, 0.0, 0.0};

  // Laser and galvo mirror
  Eigen::Vector3d mirror_m{0.3, 0.0, 0.0};     ///< point on the mirror axis; |x| is the baseline
  Eigen::Vector3d mirror_axis{0.0, 1.0, 0.0};  ///< galvo axis = the fan's spread direction
  double zero_angle_rad = 0.1;     ///< laser central direction at mirror angle 0, toward -x from z
  double mirror_start_rad = -0.2;  ///< mechanical mirror angle of the first line
  double mirror_end_rad = 0.2;     ///< of the last line; the laser plane turns by twice it
  double fan_half_angle_rad = 0.36;  ///< half opening of the laser fan (air)
  double rays_per_row = 1.2;         ///< fan rays cast per image row (peak detection needs > 1)

  // Viewports (scanner frame)
  FlatPort camera_port;  ///< in front of the camera
  FlatPort laser_port;   ///< in front of the mirror

  // Returns
  double detection_threshold = 0.002;  ///< relative intensity below which no peak is found
  double albedo_object = 0.8;          ///< PVC objects
  double albedo_pipe = 0.85;           ///< PVC pipes
  double albedo_support = 0.5;
  double albedo_floor = 0.3;
  double albedo_wall = 0.4;

  // Noise (all multiplied by --noise-scale)
  double peak_sigma_px = 0.2;       ///< sub-pixel peak localisation noise, pixels
  double mirror_jitter_rad = 2e-5;  ///< random error of the mirror angle per line
  double extra_sigma_m = 0.0;       ///< optional isotropic noise added to each point, metres

  // Calibration error: what the reconstruction believes differs from the device by these
  double calib_baseline_error_m = 0.0;  ///< added to the mirror's x position
  double calib_angle_error_rad = 0.0;   ///< added to every mirror angle
  std::array<double, 4> calib_distortion_error{0.0, 0.0, 0.0, 0.0};  ///< added to `distortion`

  // The sensor effects beyond the geometry (docs/scanner-model.md), all off by default.
  SensorEffects sensor;

  /// Where the profile was read from (its file), named by errors found after loading, such as
  /// a camera that cannot be calibrated against the laser sheet. Not part of the device.
  std::string source = "the built-in profile";

  bool hasDistortion() const { return distortion != std::array<double, 4>{0.0, 0.0, 0.0, 0.0}; }

  double linePeriod() const { return 1.0 / (scan_rate_hz * lines); }
  double mirrorAngle(int line) const;
  /// Unit central direction of the laser plane for a mechanical mirror angle.
  Eigen::Vector3d laserCentral(double mirror_angle_rad) const;
};

/// Checks every field; throws core::InputError naming `source` (and `line` when known).
void validateProfile(const ScannerProfile& profile, const std::string& source, int line = 0);

/// Reads a profile YAML (format: sim/README.md; missing keys keep their defaults, unknown
/// keys and bad values are errors naming the file and line).
ScannerProfile loadProfile(const std::filesystem::path& file);
/// loadProfile(file), or the built-in profile (validated) when `file` is empty.
ScannerProfile loadProfileOrBuiltin(const std::filesystem::path& file);

/// The profile as JSON (for sidecars), in SI units.
nlohmann::json profileJson(const ScannerProfile& profile);

}  // namespace pipescan::sim
