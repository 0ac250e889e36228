#include "pipescan/sim/scanner/ScannerModel.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <vector>

#include "ScanKernels.hpp"
#include "pipescan/core/Error.hpp"

namespace pipescan::sim {
namespace {

class ExactReconstructor final : public Reconstructor {
 public:
  explicit ExactReconstructor(const ScannerProfile& believed)
      : geometry_(believed),
        // A point lit from outside the fan (plus a margin for calibration errors) is a
        // spurious root.
        max_tan_alpha_(std::tan(std::min(believed.fan_half_angle_rad + 0.05, 1.5))) {
    for (int k = 0; k < believed.lines; ++k)
      central_.push_back(believed.laserCentral(believed.mirrorAngle(k)));
  }

  void reconstructMany(const Eigen::Vector2d* pixels, const double* guesses, std::size_t n,
                       int line, std::optional<Eigen::Vector3d>* out) const override {
    for (std::size_t i = 0; i < n; ++i) out[i].reset();
    if (line < 0 || line >= static_cast<int>(central_.size()) || n == 0) return;
    const ScannerProfile& p = geometry_.profile();
    const Eigen::Vector3d& central = central_[line];
    // The unknown is the tangent of the fan angle that lights the camera ray's point. Each
    // point starts at its guess, else at the camera ray's elevation (close to the fan angle).
    thread_local std::vector<double> starts;
    thread_local std::vector<Eigen::Vector3d> points;
    thread_local std::vector<std::uint8_t> status;
    thread_local std::vector<std::size_t> retry;
    starts.resize(n);
    points.resize(n);
    status.resize(n);
    auto guessed = [&](std::size_t i) { return guesses && std::isfinite(guesses[i]); };
    for (std::size_t i = 0; i < n; ++i)
      starts[i] = guessed(i) ? guesses[i] : central.z() * (pixels[i].y() - p.cy_px) / p.fy_px;
    kernels::Sheet sheet = geometry_.kernelSheet(central);
    sheet.max_tan = max_tan_alpha_;
    kernels::reconstructExact(geometry_.cameraOptics().kernelPort(),
                              geometry_.laserOptics().kernelPort(), geometry_.kernelImage(), sheet,
                              pixels->data(), starts.data(), n, kernels::coordinates(points),
                              status.data());
    retry.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if (status[i] == kernels::kPoint) out[i] = points[i];
      // A guess that led to a spurious root or none: search again from the pixel alone.
      if (status[i] == kernels::kNoPoint && guessed(i)) retry.push_back(i);
    }
    // A copy: each call reuses this thread's work area.
    for (const std::size_t i : std::vector<std::size_t>(retry))
      reconstructMany(&pixels[i], nullptr, 1, line, &out[i]);
  }

 private:
  ScannerGeometry geometry_;
  double max_tan_alpha_;
  std::vector<Eigen::Vector3d> central_;  // per line, as commanded
};

class PinholeReconstructor final : public Reconstructor {
 public:
  PinholeReconstructor(const ScannerProfile& believed, double min_range, double max_range)
      : profile_(believed),
        calib_(calibratePinhole(ScannerGeometry(believed), min_range, max_range)) {}

  void reconstructMany(const Eigen::Vector2d* pixels, const double*, std::size_t n, int line,
                       std::optional<Eigen::Vector3d>* out) const override {
    for (std::size_t i = 0; i < n; ++i) out[i] = reconstruct(pixels[i], line);
  }

 private:
  std::optional<Eigen::Vector3d> reconstruct(const Eigen::Vector2d& pixel, int line) const {
    if (line < 0 || line >= static_cast<int>(calib_.planes.size())) return std::nullopt;
    const Eigen::Vector3d c(0, 0, calib_.center_z_m);
    const Eigen::Vector3d d((pixel.x() - profile_.cx_px) / calib_.fx_px,
                            (pixel.y() - profile_.cy_px) / calib_.fy_px, 1.0);
    const Eigen::Vector4d& plane = calib_.planes[line];
    const Eigen::Vector3d n = plane.head<3>();
    const double denom = n.dot(d);
    if (std::abs(denom) < 1e-12) return std::nullopt;
    return c + ((plane.w() - n.dot(c)) / denom) * d;
  }

  ScannerProfile profile_;
  PinholeCalibration calib_;
};

}  // namespace

ScannerGeometry::ScannerGeometry(const ScannerProfile& profile)
    : profile_(profile),
      fan_axis_(profile.mirror_axis.normalized()),
      laser_optics_(profile.laser_port),
      camera_optics_(profile.camera_port) {}

std::optional<WaterRay> ScannerGeometry::laserRayFromCentral(const Eigen::Vector3d& central,
                                                             double alpha) const {
  return laser_optics_.trace(profile_.mirror_m, fanDirection(central, std::tan(alpha)));
}

Eigen::Vector3d ScannerGeometry::fanDirection(const Eigen::Vector3d& central,
                                              double tan_alpha) const {
  // The fan spreads along the mirror axis (docs/scanner-model.md §4.2); normalised, as the axis
  // need not be square to the central direction.
  return (central + tan_alpha * fan_axis_).normalized();
}

std::vector<Eigen::Vector2d> ScannerGeometry::fanWeights(
    const std::vector<double>& tan_alpha) const {
  // Every central direction is the zero-angle one turned about the axis, so all share its
  // component along the axis, and |central + tau axis|^2 is the same on every line.
  const double along = profile_.laserCentral(0.0).dot(fan_axis_);
  std::vector<Eigen::Vector2d> weights;
  for (const double tau : tan_alpha) {
    const double k = 1.0 / std::sqrt(1.0 + tau * tau + 2.0 * tau * along);
    weights.emplace_back(k, k * tau);
  }
  return weights;
}

void ScannerGeometry::laserFan(const Eigen::Vector3d& central, const Eigen::Vector2d* weights,
                               std::size_t n, const Eigen::Isometry3d& T_frame_scanner,
                               Eigen::Vector3f* origins, Eigen::Vector3f* directions) const {
  if (n == 0) return;
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R = T_frame_scanner.linear();
  kernels::laserFan(laser_optics_.kernelPort(), profile_.mirror_m.data(), central.data(),
                    fan_axis_.data(), weights->data(), n, R.data(),
                    T_frame_scanner.translation().data(), origins->data(), directions->data());
}

std::optional<WaterRay> ScannerGeometry::laserRay(double mirror_angle_rad, double alpha) const {
  return laserRayFromCentral(profile_.laserCentral(mirror_angle_rad), alpha);
}

std::optional<ScannerGeometry::Projection> ScannerGeometry::project(
    const Eigen::Vector3d& X) const {
  Projection p;
  std::uint8_t ok = 0;
  projectMany(&X, 1, &p.pixel, &p.outer_point, &ok);
  if (!ok) return std::nullopt;
  return p;
}

void ScannerGeometry::projectMany(const Eigen::Vector3d* X, std::size_t n, Eigen::Vector2d* pixels,
                                  Eigen::Vector3d* outer_points, std::uint8_t* ok) const {
  if (n == 0) return;
  kernels::project(camera_optics_.kernelPort(), kernelImage(), X->data(), n, pixels->data(),
                   outer_points->data(), ok);
}

kernels::Image ScannerGeometry::kernelImage() const {
  return {profile_.fx_px,
          profile_.fy_px,
          profile_.cx_px,
          profile_.cy_px,
          static_cast<double>(profile_.width_px),
          static_cast<double>(profile_.height_px)};
}

kernels::Sheet ScannerGeometry::kernelSheet(const Eigen::Vector3d& central) const {
  kernels::Sheet sheet;
  for (int k = 0; k < 3; ++k) {
    sheet.mirror[k] = profile_.mirror_m[k];
    sheet.central[k] = central[k];
    sheet.axis[k] = fan_axis_[k];
  }
  return sheet;
}

Eigen::Vector3d ScannerGeometry::pixelDirection(const Eigen::Vector2d& pixel) const {
  return Eigen::Vector3d((pixel.x() - profile_.cx_px) / profile_.fx_px,
                         (pixel.y() - profile_.cy_px) / profile_.fy_px, 1.0)
      .normalized();
}

std::optional<WaterRay> ScannerGeometry::cameraRay(const Eigen::Vector2d& pixel) const {
  return camera_optics_.trace(Eigen::Vector3d::Zero(), pixelDirection(pixel));
}

ScannerProfile believedProfile(const ScannerProfile& profile) {
  ScannerProfile b = profile;
  b.mirror_m.x() += profile.calib_baseline_error_m;
  b.mirror_start_rad += profile.calib_angle_error_rad;
  b.mirror_end_rad += profile.calib_angle_error_rad;
  for (int i = 0; i < 4; ++i) b.distortion[i] += profile.calib_distortion_error[i];
  return b;
}

PinholeCalibration calibratePinhole(const ScannerGeometry& g, double min_range, double max_range) {
  const ScannerProfile& p = g.profile();
  PinholeCalibration calib;
  // Calibration targets: points on every line's true sheet, across the fan and the range.
  struct Sample {
    Eigen::Vector3d X;
    Eigen::Vector2d pixel;
  };
  std::vector<Sample> camera_samples;
  const int fan_steps = 41, range_steps = 7;
  for (int line = 0; line < p.lines; ++line) {
    const double theta = p.mirrorAngle(line);
    std::vector<Eigen::Vector3d> sheet;
    for (int i = 0; i < fan_steps; ++i) {
      const double alpha = p.fan_half_angle_rad * (2.0 * i / (fan_steps - 1) - 1.0);
      const auto ray = g.laserRay(theta, alpha);
      if (!ray) continue;
      for (int j = 0; j < range_steps; ++j) {
        // Ranges measured as depth along the optical axis.
        const double z = min_range + (max_range - min_range) * j / (range_steps - 1);
        const double t = (z - ray->origin.z()) / ray->direction.z();
        const Eigen::Vector3d X = ray->origin + t * ray->direction;
        const auto proj = g.project(X);
        if (!proj) continue;
        // Calibration targets cover the central half of the image, as a checkerboard held
        // in front of the scanner does: the fit is best there, extrapolated beyond.
        // (Rows only for the sheets: each line's stripe has its own column.)
        if (std::abs(proj->pixel.y() - p.cy_px) > 0.25 * p.height_px) continue;
        sheet.push_back(X);
        if (line % 4 == 0 && std::abs(proj->pixel.x() - p.cx_px) <= 0.25 * p.width_px)
          camera_samples.push_back({X, proj->pixel});
      }
    }
    Eigen::Vector4d plane(0, 0, 1, 0);
    if (sheet.size() >= 3) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& X : sheet) mean += X;
      mean /= static_cast<double>(sheet.size());
      Eigen::MatrixXd A(sheet.size(), 3);
      for (std::size_t i = 0; i < sheet.size(); ++i) A.row(i) = (sheet[i] - mean).transpose();
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinV);
      const Eigen::Vector3d n = svd.matrixV().col(2);
      plane << n, n.dot(mean);
    }
    calib.planes.push_back(plane);
  }
  // A profile whose camera sees almost none of the laser sheet (a port or a mirror placed so)
  // cannot be calibrated: that is the profile's fault, not a broken invariant.
  if (camera_samples.size() <= 10u)
    throw core::InputError(core::str("the camera sees only ", camera_samples.size(),
                                     " calibration points of the laser sheet (more than 10 needed):"
                                     " check the ports, the mirror and the camera"),
                           p.source);
  // Camera: u - cx = fx X / (Z - cz); linear in fx, fy for a given cz; golden-section on cz.
  auto fit = [&](double cz, double& fx, double& fy) {
    double sxx = 0, sxu = 0, syy = 0, syv = 0;
    for (const auto& s : camera_samples) {
      const double a = s.X.x() / (s.X.z() - cz), b = s.X.y() / (s.X.z() - cz);
      sxx += a * a;
      sxu += a * (s.pixel.x() - p.cx_px);
      syy += b * b;
      syv += b * (s.pixel.y() - p.cy_px);
    }
    fx = sxu / sxx;
    fy = syv / syy;
    double sse = 0;
    for (const auto& s : camera_samples) {
      const double du = p.cx_px + fx * s.X.x() / (s.X.z() - cz) - s.pixel.x();
      const double dv = p.cy_px + fy * s.X.y() / (s.X.z() - cz) - s.pixel.y();
      sse += du * du + dv * dv;
    }
    return sse;
  };
  double lo = -0.5, hi = 0.5, fx = 0, fy = 0;
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < 80; ++i) {
    const double m1 = hi - golden * (hi - lo), m2 = lo + golden * (hi - lo);
    if (fit(m1, fx, fy) < fit(m2, fx, fy))
      hi = m2;
    else
      lo = m1;
  }
  calib.center_z_m = 0.5 * (lo + hi);
  calib.rms_px = std::sqrt(fit(calib.center_z_m, calib.fx_px, calib.fy_px) /
                           static_cast<double>(camera_samples.size()));
  (void)fx;
  (void)fy;
  return calib;
}

std::optional<Eigen::Vector3d> Reconstructor::reconstruct(const Eigen::Vector2d& pixel, int line,
                                                          double guess_tan_alpha) const {
  std::optional<Eigen::Vector3d> out;
  reconstructMany(&pixel, &guess_tan_alpha, 1, line, &out);
  return out;
}

std::unique_ptr<Reconstructor> makeReconstructor(ReconstructionModel model,
                                                 const ScannerProfile& believed, double min_range_m,
                                                 double max_range_m) {
  if (model == ReconstructionModel::kPinhole)
    return std::make_unique<PinholeReconstructor>(believed, min_range_m, max_range_m);
  return std::make_unique<ExactReconstructor>(believed);
}

}  // namespace pipescan::sim
