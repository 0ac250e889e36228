#include "pipescan/sim/scanner/Scanner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "Lens.hpp"
#include "ScanLine.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/sim/scanner/SensorEffects.hpp"
#include "pipescan/sim/scanner/WaterScattering.hpp"
#include "scene/RaySceneImpl.hpp"

namespace pipescan::sim {
namespace {

using scanline::LineBuffers;

// Farthest hit whose stripe the water's halo may lift over the threshold (effect 6): beyond,
// exp(-2 c R) / R^2 leaves nothing to lift in any tank.
constexpr double kMaxHaloRangeM = 20.0;

double albedo(const ScannerProfile& p, unsigned label) {
  switch (label) {
    case core::kLabelPipe:
      return p.albedo_pipe;
    case core::kLabelSupport:
      return p.albedo_support;
    case core::kLabelFloor:
      return p.albedo_floor;
    case core::kLabelWall:
      return p.albedo_wall;
    default:
      return p.albedo_object;
  }
}

// What a ray struck, as the peak detector compares it: label in the high half, instance in
// the low (a stripe is continuous only on one surface).
std::uint64_t surfaceKey(const GeometryTruth& g) {
  return (std::uint64_t{g.label} << 32) | g.instance;
}

// The visibility rays a line cast for lights beyond its own spots (SpotViews), as the
// benchmark replays them.
void recordVisibilityRays(const SpotViews& v, ScanRays& r) {
  for (std::size_t m = 0; m < v.occ_origin.size(); ++m)
    if (v.occ_length[m] > 0.0f) {
      r.occlusion_origin.push_back(v.occ_origin[m]);
      r.occlusion_direction.push_back(v.occ_direction[m]);
      r.occlusion_length.push_back(v.occ_length[m]);
    }
}

LineBuffers& threadBuffers() {
  thread_local LineBuffers buffers;
  return buffers;
}

// How far beyond the image a distorted lens still brings ideal (pinhole) pixels into it:
// the largest excess of the undistorted image border, sampled, plus two pixels.
Eigen::Vector2d distortionMargin(const ScannerProfile& p) {
  if (!p.hasDistortion()) return Eigen::Vector2d::Zero();
  Eigen::Vector2d margin = Eigen::Vector2d::Zero();
  for (int i = 0; i <= 64; ++i)
    for (int side = 0; side < 4; ++side) {
      const double f = i / 64.0;
      const Eigen::Vector2d d = side == 0   ? Eigen::Vector2d(f * p.width_px, 0)
                                : side == 1 ? Eigen::Vector2d(f * p.width_px, p.height_px)
                                : side == 2 ? Eigen::Vector2d(0, f * p.height_px)
                                            : Eigen::Vector2d(p.width_px, f * p.height_px);
      const Eigen::Vector2d u = toPixel(p, undistortNormalized(p.distortion, toNormalized(p, d)));
      margin = margin.cwiseMax(Eigen::Vector2d(std::max(-u.x(), u.x() - p.width_px),
                                               std::max(-u.y(), u.y() - p.height_px)));
    }
  return margin.array().ceil() + 2.0;
}

// The scanner's true optics in the real water; with a distorted lens, the ideal image is
// enlarged by `margin` on every side (pixels shift by it), since distortion moves points
// into the image that the pinhole would put outside.
ScannerProfile truthProfile(ScannerProfile p, const Water& water, const Eigen::Vector2d& margin) {
  p.camera_port.n_water = water.refractive_index;
  p.laser_port.n_water = water.refractive_index;
  p.width_px += 2 * static_cast<int>(margin.x());
  p.height_px += 2 * static_cast<int>(margin.y());
  p.cx_px += margin.x();
  p.cy_px += margin.y();
  return p;
}

// What one line cast, for the benchmark to replay.
void recordLineRays(const scanline::ScanContext& ctx, const scanline::LineState& line,
                    const LineBuffers& buf, ScanRays& r) {
  r.laser_origin = buf.origin;
  r.laser_direction = buf.direction;
  for (std::size_t m = 0; m < line.occ_count; ++m)
    if (buf.occ_length[m] > 0.0f) {
      r.occlusion_origin.push_back(buf.occ_origin[m]);
      r.occlusion_direction.push_back(buf.occ_direction[m]);
      r.occlusion_length.push_back(buf.occ_length[m]);
    }
  if (ctx.glossy) {  // the second bounces' rays and their visibility rays
    r.bounce_origin = buf.bounces.origin;
    r.bounce_direction = buf.bounces.direction;
    recordVisibilityRays(buf.bounces.views, r);
  }
  if (ctx.water_effects) recordVisibilityRays(buf.water.views, r);
}

// The lines in order, copied in parallel (a scan is several megabytes), with their stage times
// and rays.
void assemble(const std::vector<core::LabelledCloud>& per_line,
              const std::vector<ScanStages>& line_stages, const std::vector<ScanRays>& line_rays,
              int fan, ScanRays* rays, Scan& result) {
  const std::size_t lines = per_line.size();
  std::vector<std::size_t> offset(lines + 1, 0);
  for (std::size_t k = 0; k < lines; ++k) offset[k + 1] = offset[k] + per_line[k].size();
  result.points.resize(offset.back());
  core::parallelFor(lines, [&](std::size_t k) {
    std::copy(per_line[k].begin(), per_line[k].end(), result.points.begin() + offset[k]);
  });
  for (const ScanStages& s : line_stages) result.stages += s;
  result.laser_rays = lines * static_cast<std::size_t>(fan);
  if (!rays) return;
  for (const auto& r : line_rays) {
    auto append = [](auto& to, const auto& from) { to.insert(to.end(), from.begin(), from.end()); };
    append(rays->laser_origin, r.laser_origin);
    append(rays->laser_direction, r.laser_direction);
    append(rays->occlusion_origin, r.occlusion_origin);
    append(rays->occlusion_direction, r.occlusion_direction);
    append(rays->occlusion_length, r.occlusion_length);
    append(rays->bounce_origin, r.bounce_origin);
    append(rays->bounce_direction, r.bounce_direction);
  }
  result.occlusion_rays = rays->occlusion_origin.size();
}

}  // namespace

scanline::ScanContext::ScanContext(const ScannerProfile& profile,
                                   const ScannerGeometry& truth_geometry, const Water& water,
                                   const RayScene::Impl& scene, const ScanConfig& scan_config)
    : p(profile), impl(scene), config(scan_config), effects(profile.sensor) {
  rows = p.height_px;
  ns = config.noise_scale;
  for (const GeometryTruth& g : impl.truth) {
    key_of.push_back(surfaceKey(g));
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R = g.R_world_geometry;
    rotation_of.insert(rotation_of.end(), R.data(), R.data() + 9);
    albedo_of.push_back(albedo(p, g.label));
    // PVC: the objects (class ids 1 to 6) and the pipes.
    glossy_of.push_back(g.label == core::kLabelPipe ||
                        (g.label >= 1 && g.label < core::kLabelPipe));
  }
  surfaces.rotation = rotation_of.data();
  surfaces.albedo = albedo_of.data();
  surfaces.count = impl.truth.size();
  water_effects = water.scatters();
  stripe_model = effects.stripeModel() || water_effects;
  noise_floor = ns * effects.noise_floor;
  speckle_sigma = ns * speckleSigmaPx(effects);
  // With camera noise a spot below the threshold may still be found: candidates down to five
  // noise levels under it.
  lit_threshold = noise_floor > 0.0 ? std::max(0.0, p.detection_threshold - 5.0 * noise_floor)
                                    : p.detection_threshold;
  distorted = p.hasDistortion();
  glossy = effects.pvc_specular > 0.0;
  px_per_m = p.fx_px * truth_geometry.profile().camera_port.n_water;
  if (effects.smoothNormals()) corners = &impl.cornerNormals(effects.smooth_normals_rad);
}

double ScanStages::total() const {
  double sum = 0;
  for (const double t : ms) sum += t;
  return sum;
}

ScanStages& ScanStages::operator+=(const ScanStages& o) {
  for (int i = 0; i < kCount; ++i) ms[i] += o.ms[i];
  return *this;
}

ScanStages& ScanStages::operator*=(double factor) {
  for (double& t : ms) t *= factor;
  return *this;
}

Eigen::Isometry3d ConstantMotion::T_world_body(double t) const {
  Eigen::Isometry3d T = T0_;
  T.linear() =
      Eigen::AngleAxisd(w_ * t, Eigen::Vector3d::UnitZ()).toRotationMatrix() * T0_.linear();
  T.translation() = T0_.translation() + v_ * t;
  return T;
}

Eigen::Isometry3d lookAtScanner(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  // Image rows (y) point as far down the world as the view allows.
  Eigen::Vector3d y = -Eigen::Vector3d::UnitZ() + z.z() * z;
  if (y.norm() < 1e-6) y = Eigen::Vector3d::UnitY() - z.y() * z;
  y.normalize();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << x, y, z;
  T.translation() = eye;
  return T;
}

Scanner::Scanner(const ScannerProfile& profile, const Water& water, ReconstructionModel model)
    : profile_(profile),
      margin_px_(distortionMargin(profile)),
      truth_geometry_(truthProfile(profile, water, margin_px_)),
      believed_distortion_(believedProfile(profile).distortion),
      attenuation_per_m_(water.attenuation_per_m),
      water_(water),
      glow_max_(brightestGlow(water, profile.sensor, truth_geometry_,
                              profile.fx_px * water.refractive_index)),
      halo_(water, profile.fx_px * water.refractive_index, profile.sensor.stripe_sigma_px,
            2.0 * kMaxHaloRangeM + 1.0),
      halo_bound_(halo_.peakShare(2.0 * kMaxHaloRangeM + 1.0)),
      model_(model),
      reconstructor_(makeReconstructor(model, believedProfile(profile))) {
  // The fan's angles are the same on every line: evenly spread over the fan's opening.
  const int fan = static_cast<int>(std::ceil(profile.height_px * profile.rays_per_row));
  for (int i = 0; i < fan; ++i) {
    const double alpha = profile.fan_half_angle_rad * (2.0 * (i + 0.5) / fan - 1.0);
    fan_tan_.push_back(std::tan(alpha));
    fan_gain_.push_back(fanProfile(profile.sensor, alpha));
  }
  fan_weights_ = truth_geometry_.fanWeights(fan_tan_);
}

Scan Scanner::scan(const RayScene& scene, const PoseSource& truth,
                   const Eigen::Isometry3d& T_body_scanner, double t_start,
                   const ScanConfig& config, const PoseSource* assumed, ScanRays* rays) const {
  PIPESCAN_CHECK(config.deskew != Deskew::kPose || assumed != nullptr);
  checkParticleLoad(scene.scene(), profile_);
  const ScannerProfile& p = profile_;
  const int lines = p.lines;
  const int fan = static_cast<int>(fan_tan_.size());
  auto T_world_scanner = [&](const PoseSource& source, double t) {
    return source.T_world_body(t) * T_body_scanner;
  };
  Scan result;
  result.t_start = t_start;
  result.T_world_scanner_true = T_world_scanner(truth, t_start);
  result.T_world_scanner_assumed =
      assumed ? T_world_scanner(*assumed, t_start) : result.T_world_scanner_true;
  const Eigen::Isometry3d true_ref_inv = result.T_world_scanner_true.inverse();
  const Eigen::Isometry3d assumed_ref_inv = result.T_world_scanner_assumed.inverse();
  scanline::ScanContext ctx(p, truth_geometry_, water_, scene.impl(), config);
  ctx.t_start = t_start;

  std::vector<core::LabelledCloud> per_line(lines);
  std::vector<ScanRays> line_rays(rays ? lines : 0);
  std::vector<ScanStages> line_stages(config.time_stages ? lines : 0);
  core::parallelFor(static_cast<std::size_t>(lines), [&](std::size_t k_index) {
    embree::setFlushDenormals();
    const int k = static_cast<int>(k_index);
    scanline::LineState line(config, k);
    const double jitter_sigma = ctx.ns * p.mirror_jitter_rad;
    line.peak_sigma = ctx.ns * p.peak_sigma_px;
    line.iso_sigma = ctx.ns * p.extra_sigma_m;
    line.t = t_start + k * p.linePeriod();
    line.T_ws = T_world_scanner(truth, line.t);
    line.T_sw = line.T_ws.inverse();
    line.theta = p.mirrorAngle(k) + (jitter_sigma != 0.0 ? jitter_sigma * line.rng.normal() : 0.0);
    LineBuffers& buf = threadBuffers();
    buf.reset(fan, ctx.rows);
    if (!castFan(ctx, line, buf)) {  // 1. the fan into the water (§4.2-3)
      if (config.time_stages) line_stages[k] = line.stages;
      return;  // a view's line that meets nothing it keeps
    }
    litSpots(ctx, line, buf);        // 2. return strengths (§4.5)
    seenSpots(ctx, line, buf);       //    and where the camera sees them (§4.4)
    stripeProfiles(ctx, line, buf);  // 3. peak detection (§4.6)
    detectPeaks(ctx, line, buf);
    falsePeaks(ctx, line, buf);
    measurePeaks(ctx, line, buf);  // 4. measurement noise (§4.7)
    // Assembly in the start frame (§6): each line's own pose, or none.
    Eigen::Isometry3d T_line_to_ref = Eigen::Isometry3d::Identity();
    if (config.deskew == Deskew::kTruth) T_line_to_ref = true_ref_inv * line.T_ws;
    if (config.deskew == Deskew::kPose)
      T_line_to_ref = assumed_ref_inv * T_world_scanner(*assumed, line.t);
    reconstructLine(ctx, T_line_to_ref, true_ref_inv, line, buf, per_line[k]);  // 5.
    if (config.time_stages) line_stages[k] = line.stages;
    if (rays) recordLineRays(ctx, line, buf, line_rays[k]);
  });
  assemble(per_line, line_stages, line_rays, fan, rays, result);
  return result;
}

}  // namespace pipescan::sim
