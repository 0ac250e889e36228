#include "pipescan/sim/scanner/ScannerProfile.hpp"

#include <Eigen/Geometry>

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

}  // namespace

double ScannerProfile::mirrorAngle(int line) const {
  if (lines <= 1) return mirror_start_rad;
  return mirror_start_rad + (mirror_end_rad - mirror_start_rad) * line / (lines - 1);
}

Eigen::Vector3d ScannerProfile::laserCentral(double mirror_angle_rad) const {
  // A mirror turned by theta turns the reflected plane by 2 theta (scanner-model.md §4.2).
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
  // Every line's laser plane must leave the housing through the laser port.
  for (double angle : {p.mirror_start_rad, p.mirror_end_rad}) {
    const Eigen::Vector3d d = p.laserCentral(angle);
    need(d.dot(p.laser_port.normal) > 0.05 && throughPort(p.laser_port, p.mirror_m, d).has_value(),
         str("the laser points away from the laser port at mirror angle ", angle / kDeg, " deg"));
  }
}

namespace {
ScannerProfile parseProfileFile(const std::filesystem::path& file);
}  // namespace

ScannerProfile loadProfile(const std::filesystem::path& file) {
  return translateYamlErrors(file.string(), [&] { return parseProfileFile(file); });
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
               "calibration_error"},
              "profile");
  auto get = [&](const YAML::Node& n, const char* key, double& v, double scale = 1.0) {
    if (n[key]) v = r.number(n[key], key) * scale;
  };
  if (const auto n = root["timing"]) {
    r.allowKeys(n, {"lines", "scan_rate_hz"}, "timing");
    if (n["lines"]) {
      const double lines = r.number(n["lines"], "lines");
      if (lines != std::floor(lines) || lines < 1 || lines > kMaxLines)
        r.fail(n["lines"], str("lines must be a whole number 1 to ", kMaxLines));
      p.lines = static_cast<int>(lines);
    }
    get(n, "scan_rate_hz", p.scan_rate_hz);
  }
  if (const auto n = root["camera"]) {
    r.allowKeys(n, {"width_px", "height_px", "fx_px", "fy_px", "cx_px", "cy_px"}, "camera");
    double w = p.width_px, h = p.height_px;
    get(n, "width_px", w);
    get(n, "height_px", h);
    if (!(w >= 2 && w <= kMaxImagePx)) r.fail(n["width_px"], str("width_px must be 2 to ", kMaxImagePx));
    if (!(h >= 2 && h <= kMaxImagePx))
      r.fail(n["height_px"], str("height_px must be 2 to ", kMaxImagePx));
    p.width_px = static_cast<int>(w);
    p.height_px = static_cast<int>(h);
    get(n, "fx_px", p.fx_px);
    get(n, "fy_px", p.fy_px);
    get(n, "cx_px", p.cx_px);
    get(n, "cy_px", p.cy_px);
  }
  if (const auto n = root["laser"]) {
    r.allowKeys(n,
                {"mirror_position_m", "mirror_axis", "zero_angle_deg", "mirror_start_deg",
                 "mirror_end_deg", "fan_half_angle_deg", "rays_per_row"},
                "laser");
    if (n["mirror_position_m"])
      p.mirror_m = r.vector(n["mirror_position_m"], 3, "mirror_position_m");
    if (n["mirror_axis"]) p.mirror_axis = r.vector(n["mirror_axis"], 3, "mirror_axis");
    get(n, "zero_angle_deg", p.zero_angle_rad, kDeg);
    get(n, "mirror_start_deg", p.mirror_start_rad, kDeg);
    get(n, "mirror_end_deg", p.mirror_end_rad, kDeg);
    get(n, "fan_half_angle_deg", p.fan_half_angle_rad, kDeg);
    get(n, "rays_per_row", p.rays_per_row);
  }
  if (root["camera_port"]) readPort(r, root["camera_port"], p.camera_port, "camera_port");
  if (root["laser_port"]) readPort(r, root["laser_port"], p.laser_port, "laser_port");
  if (const auto n = root["returns"]) {
    r.allowKeys(n, {"detection_threshold", "albedo"}, "returns");
    get(n, "detection_threshold", p.detection_threshold);
    if (const auto a = n["albedo"]) {
      r.allowKeys(a, {"object", "pipe", "support", "floor", "wall"}, "albedo");
      get(a, "object", p.albedo_object);
      get(a, "pipe", p.albedo_pipe);
      get(a, "support", p.albedo_support);
      get(a, "floor", p.albedo_floor);
      get(a, "wall", p.albedo_wall);
    }
  }
  if (const auto n = root["noise"]) {
    r.allowKeys(n, {"peak_sigma_px", "mirror_jitter_deg", "extra_sigma_m"}, "noise");
    get(n, "peak_sigma_px", p.peak_sigma_px);
    get(n, "mirror_jitter_deg", p.mirror_jitter_rad, kDeg);
    get(n, "extra_sigma_m", p.extra_sigma_m);
  }
  if (const auto n = root["calibration_error"]) {
    r.allowKeys(n, {"baseline_m", "angle_deg"}, "calibration_error");
    get(n, "baseline_m", p.calib_baseline_error_m);
    get(n, "angle_deg", p.calib_angle_error_rad, kDeg);
  }
  validateProfile(p, source);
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
  return {{"lines", p.lines},
          {"scan_rate_hz", p.scan_rate_hz},
          {"camera",
           {{"width_px", p.width_px},
            {"height_px", p.height_px},
            {"fx_px", p.fx_px},
            {"fy_px", p.fy_px},
            {"cx_px", p.cx_px},
            {"cy_px", p.cy_px}}},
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
           {{"baseline_m", p.calib_baseline_error_m}, {"angle_rad", p.calib_angle_error_rad}}}};
}

}  // namespace pipescan::sim
