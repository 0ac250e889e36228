#include "pipescan/sim/scanner/ScannerProfile.hpp"

#include <Eigen/Geometry>

#include "Lens.hpp"
#include "YamlReader.hpp"
#include "pipescan/core/AtomicFile.hpp"

namespace pipescan::sim {
namespace {

using core::InputError;
using core::str;

constexpr double kDeg = M_PI / 180.0;
// Bounds on a profile's sizes: 50 times the paper's device in each, and a scan of at most
// 2e7 rays (40 times the paper's 4.8e5; under 1 GB of points at most).
constexpr int kMaxLines = 20000;
constexpr int kMaxImagePx = 16384;
constexpr double kMaxRaysPerRow = 64.0;
constexpr double kMaxRaysPerScan = 2e7;

void readPort(const Reader& r, const YAML::Node& n, FlatPort& port, const char* what) {
  r.allowKeys(n, {"point_m", "normal", "thickness_m", "n_air", "n_glass", "n_water"}, what);
  if (n["point_m"]) port.point = r.vector(n["point_m"], 3, "point_m");
  if (n["normal"]) {
    port.normal = r.vector(n["normal"], 3, "normal");
    if (port.normal.norm() < 1e-9) r.fail(n["normal"], "port normal is zero");
    port.normal.normalize();
  }
  if (n["thickness_m"]) port.thickness_m = r.number(n["thickness_m"], "thickness_m");
  if (n["n_air"]) port.n_air = r.number(n["n_air"], "n_air");
  if (n["n_glass"]) port.n_glass = r.number(n["n_glass"], "n_glass");
  if (n["n_water"]) port.n_water = r.number(n["n_water"], "n_water");
}

void checkPort(const FlatPort& p, const char* what, const std::string& source, int line) {
  if (!(p.thickness_m > 0.0))
    throw InputError(str(what, ": thickness_m must be positive (got ", p.thickness_m, ")"), source,
                     line);
  for (double n : {p.n_air, p.n_glass, p.n_water})
    if (!(n >= 1.0))
      throw InputError(str(what, ": refractive indices must be at least 1 (got ", n, ")"), source,
                       line);
  if (!p.point.allFinite() || std::abs(p.normal.norm() - 1.0) > 1e-6)
    throw InputError(str(what, ": point and unit normal needed"), source, line);
  // The camera centre (origin) must be behind the port, inside the housing.
  if (!((p.point).dot(p.normal) > 0.0))
    throw InputError(str(what, ": the scanner origin must be behind the port (point . normal > 0)"),
                     source, line);
}

// The sensor effects' fields (SensorEffects) and the lens distortion.
template <class Need>
void checkSensor(const ScannerProfile& p, const Need& need) {
  const SensorEffects& e = p.sensor;
  need(e.noise_floor >= 0 && e.noise_floor < 1, "sensor.noise_floor must be in [0, 1)");
  need(e.stripe_sigma_px >= 0.1 && e.stripe_sigma_px <= 50,
       str("sensor.stripe_sigma_px must be 0.1 to 50 pixels (got ", e.stripe_sigma_px, ")"));
  need(e.sheet_thickness_m >= 0 && e.sheet_thickness_m <= 0.1,
       "sensor.sheet_thickness_mm must be 0 to 100");
  need(e.fan_falloff_rad >= 0 && e.fan_falloff_rad < 1.5,
       "sensor.fan_falloff_deg must be 0 (flat) to 86");
  need(e.saturation == 0 || e.saturation > p.detection_threshold,
       str("sensor.saturation must be 0 (never) or above detection_threshold (",
           p.detection_threshold, ")"));
  need(e.speckle_contrast >= 0 && e.speckle_contrast <= 1,
       "sensor.speckle_contrast must be in [0, 1]");
  need(e.wavelength_m >= 200e-9 && e.wavelength_m <= 2000e-9,
       "sensor.wavelength_nm must be 200 to 2000");
  need(e.f_number >= 0.5 && e.f_number <= 64, "sensor.f_number must be 0.5 to 64");
  need(e.pixel_pitch_m >= 0.5e-6 && e.pixel_pitch_m <= 100e-6,
       "sensor.pixel_pitch_um must be 0.5 to 100");
  need(e.pvc_specular >= 0 && e.pvc_specular <= 1, "sensor.pvc_specular must be in [0, 1]");
  need(e.pvc_gloss >= 1 && e.pvc_gloss <= 10000, "sensor.pvc_gloss must be 1 to 10000");
  need(e.smooth_normals_rad >= 0 && e.smooth_normals_rad <= M_PI / 2 + 1e-12,
       "sensor.smooth_normals_deg must be 0 (the facets' normals) to 90");
  // The distortion (the lens's and the calibrated one) must map the image one to one: its
  // inverse must settle at every corner and edge midpoint and come back to where it began.
  for (const auto& [k, what] :
       {std::pair{p.distortion, "camera.distortion"},
        std::pair{std::array<double, 4>{p.distortion[0] + p.calib_distortion_error[0],
                                        p.distortion[1] + p.calib_distortion_error[1],
                                        p.distortion[2] + p.calib_distortion_error[2],
                                        p.distortion[3] + p.calib_distortion_error[3]},
                  "the calibrated distortion"}}) {
    for (double c : k) need(std::abs(c) <= 10, str(what, ": coefficients must be within +-10"));
    for (double u : {0.0, 0.5, 1.0})
      for (double v : {0.0, 0.5, 1.0}) {
        const Eigen::Vector2d x_d = toNormalized(p, {u * p.width_px, v * p.height_px});
        const Eigen::Vector2d x = undistortNormalized(k, x_d);
        need(x.allFinite() && (distortNormalized(k, x) - x_d).norm() < 1e-9,
             str(what,
                 " does not map the image one to one (its inverse does not settle at "
                 "pixel ",
                 u * p.width_px, ", ", v * p.height_px, ")"));
      }
  }
}

}  // namespace

double ScannerProfile::mirrorAngle(int line) const {
  if (lines <= 1) return mirror_start_rad;
  return mirror_start_rad + (mirror_end_rad - mirror_start_rad) * line / (lines - 1);
}

Eigen::Vector3d ScannerProfile::laserCentral(double mirror_angle_rad) const {
  // A mirror turned by theta turns the reflected plane by 2 theta (docs/scanner-model.md §4.2).
  const Eigen::Vector3d a = mirror_axis.normalized();
  const Eigen::Vector3d zero = Eigen::AngleAxisd(-zero_angle_rad, a) * Eigen::Vector3d::UnitZ();
  return Eigen::AngleAxisd(-2.0 * mirror_angle_rad, a) * zero;
}

void validateProfile(const ScannerProfile& p, const std::string& source, int line) {
  auto need = [&](bool ok, const std::string& reason) {
    if (!ok) throw InputError(reason, source, line);
  };
  // Bounds on every size a profile sets: a scan's memory grows with lines x rows x rays_per_row
  // (the paper's device: 400 x 1000 x 1.2), so 21 bytes (`timing: {lines: 1e9}`) once asked
  // for more than 4 GB.
  need(p.lines >= 1 && p.lines <= kMaxLines,
       str("lines must be 1 to ", kMaxLines, " (got ", p.lines, ")"));
  need(p.width_px <= kMaxImagePx && p.height_px <= kMaxImagePx,
       str("the image may have at most ", kMaxImagePx, " x ", kMaxImagePx, " pixels"));
  need(p.rays_per_row <= kMaxRaysPerRow, str("rays_per_row must be at most ", kMaxRaysPerRow));
  need(double(p.lines) * p.height_px * p.rays_per_row <= kMaxRaysPerScan,
       str("lines x height_px x rays_per_row is ", double(p.lines) * p.height_px * p.rays_per_row,
           " rays a scan, more than ", kMaxRaysPerScan));
  need(p.scan_rate_hz > 0, "scan_rate_hz must be positive");
  need(p.width_px >= 2 && p.height_px >= 2, "the image needs at least 2 x 2 pixels");
  need(p.fx_px > 0 && p.fy_px > 0, "focal lengths must be positive");
  need(std::abs(p.mirror_axis.norm()) > 1e-9, "mirror_axis is zero");
  need(p.fan_half_angle_rad > 0 && p.fan_half_angle_rad < 1.5,
       "fan_half_angle must be in (0, 86) deg");
  need(p.rays_per_row >= 1.0, "rays_per_row must be at least 1");
  need(p.detection_threshold >= 0, "detection_threshold must not be negative");
  need(p.peak_sigma_px >= 0 && p.mirror_jitter_rad >= 0 && p.extra_sigma_m >= 0,
       "noise levels must not be negative");
  for (double a : {p.albedo_object, p.albedo_pipe, p.albedo_support, p.albedo_floor, p.albedo_wall})
    need(a >= 0 && a <= 1, "albedo must be in [0, 1]");
  checkPort(p.camera_port, "camera_port", source, line);
  checkPort(p.laser_port, "laser_port", source, line);
  checkSensor(p, need);
  // Every line's laser plane must leave the housing through the laser port.
  for (double angle : {p.mirror_start_rad, p.mirror_end_rad}) {
    const Eigen::Vector3d d = p.laserCentral(angle);
    need(d.dot(p.laser_port.normal) > 0.05 && throughPort(p.laser_port, p.mirror_m, d).has_value(),
         str("the laser points away from the laser port at mirror angle ", angle / kDeg, " deg"));
  }
}

namespace {
ScannerProfile parseProfileFile(const std::filesystem::path& file);

// A number at `key` of `n`, when there, times `scale` (degrees in files, radians inside).
void get(const Reader& r, const YAML::Node& n, const char* key, double& v, double scale = 1.0) {
  if (n[key]) v = r.number(n[key], key) * scale;
}

std::array<double, 4> distortion(const Reader& r, const YAML::Node& n, const char* what) {
  const Eigen::VectorXd k = r.vector(n, 4, what);
  return std::array<double, 4>{k[0], k[1], k[2], k[3]};
}

// One section of the profile file each.
void readTiming(const Reader& r, const YAML::Node& n, ScannerProfile& p) {
  r.allowKeys(n, {"lines", "scan_rate_hz"}, "timing");
  if (n["lines"]) {
    const double lines = r.number(n["lines"], "lines");
    if (lines != std::floor(lines) || lines < 1 || lines > kMaxLines)
      r.fail(n["lines"], str("lines must be a whole number 1 to ", kMaxLines));
    p.lines = static_cast<int>(lines);
  }
  get(r, n, "scan_rate_hz", p.scan_rate_hz);
}

void readCamera(const Reader& r, const YAML::Node& n, ScannerProfile& p) {
  r.allowKeys(n, {"width_px", "height_px", "fx_px", "fy_px", "cx_px", "cy_px", "distortion"},
              "camera");
  if (n["distortion"]) p.distortion = distortion(r, n["distortion"], "camera.distortion");
  double w = p.width_px, h = p.height_px;
  get(r, n, "width_px", w);
  get(r, n, "height_px", h);
  if (!(w >= 2 && w <= kMaxImagePx))
    r.fail(n["width_px"], str("width_px must be 2 to ", kMaxImagePx));
  if (!(h >= 2 && h <= kMaxImagePx))
    r.fail(n["height_px"], str("height_px must be 2 to ", kMaxImagePx));
  p.width_px = static_cast<int>(w);
  p.height_px = static_cast<int>(h);
  get(r, n, "fx_px", p.fx_px);
  get(r, n, "fy_px", p.fy_px);
  get(r, n, "cx_px", p.cx_px);
  get(r, n, "cy_px", p.cy_px);
}

void readLaser(const Reader& r, const YAML::Node& n, ScannerProfile& p) {
  r.allowKeys(n,
              {"mirror_position_m", "mirror_axis", "zero_angle_deg", "mirror_start_deg",
               "mirror_end_deg", "fan_half_angle_deg", "rays_per_row"},
              "laser");
  if (n["mirror_position_m"]) p.mirror_m = r.vector(n["mirror_position_m"], 3, "mirror_position_m");
  if (n["mirror_axis"]) p.mirror_axis = r.vector(n["mirror_axis"], 3, "mirror_axis");
  get(r, n, "zero_angle_deg", p.zero_angle_rad, kDeg);
  get(r, n, "mirror_start_deg", p.mirror_start_rad, kDeg);
  get(r, n, "mirror_end_deg", p.mirror_end_rad, kDeg);
  get(r, n, "fan_half_angle_deg", p.fan_half_angle_rad, kDeg);
  get(r, n, "rays_per_row", p.rays_per_row);
}

void readReturns(const Reader& r, const YAML::Node& n, ScannerProfile& p) {
  r.allowKeys(n, {"detection_threshold", "albedo"}, "returns");
  get(r, n, "detection_threshold", p.detection_threshold);
  if (const auto a = n["albedo"]) {
    r.allowKeys(a, {"object", "pipe", "support", "floor", "wall"}, "albedo");
    get(r, a, "object", p.albedo_object);
    get(r, a, "pipe", p.albedo_pipe);
    get(r, a, "support", p.albedo_support);
    get(r, a, "floor", p.albedo_floor);
    get(r, a, "wall", p.albedo_wall);
  }
}

void readNoise(const Reader& r, const YAML::Node& n, ScannerProfile& p) {
  r.allowKeys(n, {"peak_sigma_px", "mirror_jitter_deg", "extra_sigma_m"}, "noise");
  get(r, n, "peak_sigma_px", p.peak_sigma_px);
  get(r, n, "mirror_jitter_deg", p.mirror_jitter_rad, kDeg);
  get(r, n, "extra_sigma_m", p.extra_sigma_m);
}

void readCalibrationError(const Reader& r, const YAML::Node& n, ScannerProfile& p) {
  r.allowKeys(n, {"baseline_m", "angle_deg", "distortion"}, "calibration_error");
  if (n["distortion"])
    p.calib_distortion_error = distortion(r, n["distortion"], "calibration_error.distortion");
  get(r, n, "baseline_m", p.calib_baseline_error_m);
  get(r, n, "angle_deg", p.calib_angle_error_rad, kDeg);
}

void readSensor(const Reader& r, const YAML::Node& n, ScannerProfile& p) {
  r.allowKeys(n,
              {"noise_floor", "stripe_sigma_px", "sheet_thickness_mm", "fan_falloff_deg",
               "mixed_returns", "saturation", "speckle_contrast", "wavelength_nm", "f_number",
               "pixel_pitch_um", "pvc_specular", "pvc_gloss", "smooth_normals_deg"},
              "sensor");
  SensorEffects& e = p.sensor;
  // Each value checked where it stands, so the error names its line.
  auto at_least = [&](const char* key, double& v, double lo, double scale = 1.0) {
    if (!n[key]) return;
    get(r, n, key, v, scale);
    if (!(v >= lo * scale)) r.fail(n[key], str("sensor.", key, " must be at least ", lo));
  };
  at_least("noise_floor", e.noise_floor, 0.0);
  at_least("stripe_sigma_px", e.stripe_sigma_px, 0.1);
  at_least("sheet_thickness_mm", e.sheet_thickness_m, 0.0, 1e-3);
  at_least("fan_falloff_deg", e.fan_falloff_rad, 0.0, kDeg);
  at_least("saturation", e.saturation, 0.0);
  at_least("speckle_contrast", e.speckle_contrast, 0.0);
  at_least("wavelength_nm", e.wavelength_m, 200.0, 1e-9);
  at_least("f_number", e.f_number, 0.5);
  at_least("pixel_pitch_um", e.pixel_pitch_m, 0.5, 1e-6);
  at_least("pvc_specular", e.pvc_specular, 0.0);
  at_least("pvc_gloss", e.pvc_gloss, 1.0);
  at_least("smooth_normals_deg", e.smooth_normals_rad, 0.0, kDeg);
  if (const auto m = n["mixed_returns"]) {
    try {
      e.mixed_returns = m.as<bool>();
    } catch (const YAML::Exception&) {
      r.fail(m, "sensor.mixed_returns must be true or false");
    }
  }
}

}  // namespace

ScannerProfile loadProfile(const std::filesystem::path& file) {
  return translateYamlErrors(file.string(), [&] { return parseProfileFile(file); });
}

ScannerProfile loadProfileOrBuiltin(const std::filesystem::path& file) {
  if (!file.empty()) return loadProfile(file);
  const ScannerProfile profile;
  validateProfile(profile, "built-in profile");
  return profile;
}

namespace {
ScannerProfile parseProfileFile(const std::filesystem::path& file) {
  const std::string source = file.string();
  core::checkInputFile(file);  // a regular file within the size limit, named in the error
  YAML::Node root;
  try {
    root = YAML::Load(core::readFile(file));
  } catch (const YAML::Exception& e) {
    throw InputError(str("YAML syntax: ", e.msg), source, e.mark.line + 1);
  }
  const Reader r(source);
  ScannerProfile p;
  r.allowKeys(root,
              {"timing", "camera", "laser", "camera_port", "laser_port", "returns", "noise",
               "calibration_error", "sensor"},
              "profile");
  if (const auto n = root["timing"]) readTiming(r, n, p);
  if (const auto n = root["camera"]) readCamera(r, n, p);
  if (const auto n = root["laser"]) readLaser(r, n, p);
  if (root["camera_port"]) readPort(r, root["camera_port"], p.camera_port, "camera_port");
  if (root["laser_port"]) readPort(r, root["laser_port"], p.laser_port, "laser_port");
  if (const auto n = root["returns"]) readReturns(r, n, p);
  if (const auto n = root["noise"]) readNoise(r, n, p);
  if (const auto n = root["calibration_error"]) readCalibrationError(r, n, p);
  if (const auto n = root["sensor"]) readSensor(r, n, p);
  validateProfile(p, source);
  p.source = source;
  return p;
}
}  // namespace

nlohmann::json profileJson(const ScannerProfile& p) {
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
  auto port = [&](const FlatPort& f) {
    return nlohmann::json{{"point_m", vec(f.point)},      {"normal", vec(f.normal)},
                          {"thickness_m", f.thickness_m}, {"n_air", f.n_air},
                          {"n_glass", f.n_glass},         {"n_water", f.n_water}};
  };
  nlohmann::json j = {{"lines", p.lines},
                      {"scan_rate_hz", p.scan_rate_hz},
                      {"camera",
                       {{"width_px", p.width_px},
                        {"height_px", p.height_px},
                        {"fx_px", p.fx_px},
                        {"fy_px", p.fy_px},
                        {"cx_px", p.cx_px},
                        {"cy_px", p.cy_px},
                        {"distortion", p.distortion}}},
                      {"laser",
                       {{"mirror_position_m", vec(p.mirror_m)},
                        {"mirror_axis", vec(p.mirror_axis)},
                        {"zero_angle_rad", p.zero_angle_rad},
                        {"mirror_start_rad", p.mirror_start_rad},
                        {"mirror_end_rad", p.mirror_end_rad},
                        {"fan_half_angle_rad", p.fan_half_angle_rad},
                        {"rays_per_row", p.rays_per_row}}},
                      {"camera_port", port(p.camera_port)},
                      {"laser_port", port(p.laser_port)},
                      {"returns",
                       {{"detection_threshold", p.detection_threshold},
                        {"albedo",
                         {{"object", p.albedo_object},
                          {"pipe", p.albedo_pipe},
                          {"support", p.albedo_support},
                          {"floor", p.albedo_floor},
                          {"wall", p.albedo_wall}}}}},
                      {"noise",
                       {{"peak_sigma_px", p.peak_sigma_px},
                        {"mirror_jitter_rad", p.mirror_jitter_rad},
                        {"extra_sigma_m", p.extra_sigma_m}}},
                      {"calibration_error",
                       {{"baseline_m", p.calib_baseline_error_m},
                        {"angle_rad", p.calib_angle_error_rad},
                        {"distortion", p.calib_distortion_error}}},
                      {"sensor",
                       {{"noise_floor", p.sensor.noise_floor},
                        {"stripe_sigma_px", p.sensor.stripe_sigma_px},
                        {"sheet_thickness_m", p.sensor.sheet_thickness_m},
                        {"fan_falloff_rad", p.sensor.fan_falloff_rad},
                        {"mixed_returns", p.sensor.mixed_returns},
                        {"saturation", p.sensor.saturation},
                        {"speckle_contrast", p.sensor.speckle_contrast},
                        {"wavelength_m", p.sensor.wavelength_m},
                        {"f_number", p.sensor.f_number},
                        {"pixel_pitch_m", p.sensor.pixel_pitch_m},
                        {"pvc_specular", p.sensor.pvc_specular},
                        {"pvc_gloss", p.sensor.pvc_gloss}}}};
  // Written only when on, so that profiles from before it keep their bytes (and output keys).
  if (p.sensor.smoothNormals()) j["sensor"]["smooth_normals_rad"] = p.sensor.smooth_normals_rad;
  return j;
}

}  // namespace pipescan::sim
