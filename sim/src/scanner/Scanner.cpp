#include "pipescan/sim/scanner/Scanner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "Lens.hpp"
#include "ScanKernels.hpp"
#include "SecondBounces.hpp"
#include "WaterReturns.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/sim/scanner/SensorEffects.hpp"
#include "pipescan/sim/scanner/WaterScattering.hpp"
#include "scene/RaySceneImpl.hpp"

namespace pipescan::sim {
namespace {

// Offset of visibility rays from the surface and the port, so they do not hit either.
constexpr float kOcclusionEpsM = 1e-4f;
// A stripe is continuous between two fan rays only within these gaps (else a depth edge).
constexpr double kMaxRowGapPx = 4.0;
constexpr double kMaxPointGapM = 0.03;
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

// The strongest stripe sample of an image row, interpolated to the row's centre.
struct RowPeak {
  double u = 0, intensity = 0;
  double amplitude = 0;  // in the image (SensorEffects); the intensity without a stripe model
  double sigma_px = 0;   // the stripe's width there, with a stripe model
  double tan_alpha = 0;  // of the light that made it (interpolated between fan rays)
  double pedestal = 0;   // the water's glow and halo under the stripe (effect 6)
  double slope = 0;      // the glow's slope along the row there, per pixel
  Eigen::Vector3d world;
  std::uint64_t key = 0;  // surfaceKey of what it lies on
};

// One line's working arrays, kept per thread so that lines do not allocate.
struct LineBuffers {
  std::vector<Eigen::Vector3f> origin, direction, occ_origin, occ_direction;
  std::vector<float> occ_length;
  embree::BatchHits hits;
  // Of each fan ray: its hit and the hit's brightness (NaN: no hit).
  std::vector<Eigen::Vector3d> world, world_scanner;
  std::vector<double> intensity;
  std::vector<RowPeak> peaks;                           // by image row
  std::vector<std::uint8_t> has_peak;                   // by image row
  std::vector<int> lit;                                 // fan rays bright enough to detect
  std::vector<Eigen::Vector3d> lit_scanner, lit_world;  // their spots, scanner and world frame
  std::vector<double> lit_intensity;                    // their brightness
  std::vector<Eigen::Vector2d> pixels;                  // their projections into the image
  std::vector<Eigen::Vector3d> port_points;             // where their camera paths leave the water
  std::vector<Eigen::Vector3d> to_port;  // unit, from the spot to there (world frame)
  std::vector<double> to_port_length;
  std::vector<std::uint8_t> seen;  // projected onto the image (then a visibility ray, in order)
  // Of each lit spot: seen and not in the triangulation shadow, and then its surfaceKey; of it
  // and the next, the rows between (peakSpans).
  std::vector<std::uint8_t> usable;
  std::vector<std::uint64_t> lit_key;
  std::vector<double> span_ok, row_begin, row_end;
  std::vector<double> draws;              // the peak noise's standard normals, by row
  std::vector<double> effect_draws;       // and the sensor effects' (SensorEffects)
  std::vector<Eigen::Vector2d> measured;  // noisy peak pixels, by row
  std::vector<int> measured_row;          // and the row of each
  std::vector<double> guesses;            // their fan tangents, to start the search
  std::vector<std::optional<Eigen::Vector3d>> reconstructed;
  // The sensor effects' (SensorEffects, WaterScattering): of each lit spot, its stripe's peak and
  // width, its surface normal and camera-to-spot, the water's light under its stripe; the
  // measured pixels normalised, before and after undistortion; and a line's second bounces
  // and water returns.
  std::vector<double> lit_amplitude, lit_sigma;
  std::vector<Eigen::Vector3d> normals, views;
  std::vector<double> lit_pedestal, lit_slope;
  std::vector<Eigen::Vector2d> distorted, undistorted;
  std::vector<double> undistorted_ok;
  SecondBounces bounces;  // effect 5
  WaterLine water;        // effect 6
  struct {                // the glow under each lit spot's stripe (glowMany)
    std::vector<Eigen::Vector3d> direction;
    std::vector<double> path, gain, intensity;
    GlowScratch scratch;
  } water_glow;
  std::unique_ptr<bool[]> blocked;
  std::size_t blocked_size = 0;

  std::vector<int> peak_rows;  // rows with a peak, in order (and to clear at the next line)

  // Sizes the arrays for a line. Only what a line reads before writing is cleared: the loops
  // below write every other entry (a scan has 400 lines of 1200 rays: clearing whole arrays
  // each line would cost more than some of the work).
  void reset(int fan, int rows) {
    const auto n = static_cast<std::size_t>(fan);
    origin.resize(n);
    direction.resize(n);
    occ_origin.resize(n);
    occ_direction.resize(n);
    occ_length.resize(n);
    for (auto* v : {&world, &world_scanner, &lit_scanner, &lit_world}) v->resize(n);
    lit.resize(n);
    intensity.resize(n);
    for (auto* v : {&lit_intensity, &lit_amplitude, &lit_sigma, &lit_pedestal, &lit_slope, &span_ok,
                    &row_begin, &row_end})
      v->resize(n);
    usable.resize(n);
    lit_key.resize(n);
    peaks.resize(static_cast<std::size_t>(rows));
    if (has_peak.size() != static_cast<std::size_t>(rows)) {
      has_peak.assign(static_cast<std::size_t>(rows), 0);
    } else {
      for (const int row : peak_rows) has_peak[static_cast<std::size_t>(row)] = 0;
    }
    peak_rows.clear();
    if (blocked_size < n) {
      blocked.reset(new bool[n]);
      blocked_size = n;
    }
  }
};

// Times a line's stages when asked to: lap() adds the time since the last lap to a stage.
class StageClock {
 public:
  explicit StageClock(bool on) : on_(on) {
    if (on_) last_ = std::chrono::steady_clock::now();
  }
  void lap(double& stage_ms) {
    if (!on_) return;
    const auto now = std::chrono::steady_clock::now();
    stage_ms += std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point last_;
};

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

}  // namespace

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
  const RayScene::Impl& impl = scene.impl();
  const int lines = p.lines;
  const int rows = p.height_px;
  const int fan = static_cast<int>(fan_tan_.size());
  const double ns = config.noise_scale;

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

  // What a ray can strike, by top-level geometry id (as Embree reports it).
  std::vector<double> rotation_of, albedo_of;
  std::vector<std::uint8_t> glossy_of;  // PVC: objects and pipes (effect 5)
  std::vector<std::uint64_t> key_of;
  for (const GeometryTruth& g : impl.truth) {
    key_of.push_back(surfaceKey(g));
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R = g.R_world_geometry;
    rotation_of.insert(rotation_of.end(), R.data(), R.data() + 9);
    albedo_of.push_back(albedo(p, g.label));
    // PVC: the objects (class ids 1 to 6) and the pipes.
    glossy_of.push_back(g.label == core::kLabelPipe ||
                        (g.label >= 1 && g.label < core::kLabelPipe));
  }
  kernels::Surfaces surfaces;
  surfaces.rotation = rotation_of.data();
  surfaces.albedo = albedo_of.data();
  surfaces.count = impl.truth.size();
  // Sensor effects (SensorEffects.hpp): each is skipped entirely when off, so a profile
  // without them gives the same bits as before they existed.
  const SensorEffects& effects = p.sensor;
  const bool water_effects = water_.scatters();  // effect 6
  const bool stripe_model = effects.stripeModel() || water_effects;
  const double noise_floor = ns * effects.noise_floor;
  const double speckle_sigma = ns * speckleSigmaPx(effects);
  // With camera noise a spot below the threshold may still be found: candidates down to five
  // noise levels under it.
  const double lit_threshold = noise_floor > 0.0
                                   ? std::max(0.0, p.detection_threshold - 5.0 * noise_floor)
                                   : p.detection_threshold;
  const bool distorted = p.hasDistortion();
  const bool glossy = effects.pvc_specular > 0.0;
  const double px_per_m = p.fx_px * truth_geometry_.profile().camera_port.n_water;
  // Smooth shading normals (effect 7b), by top-level geometry and triangle corner.
  const auto* corners =
      effects.smoothNormals() ? &impl.cornerNormals(effects.smooth_normals_rad) : nullptr;
  std::vector<core::LabelledCloud> per_line(lines);
  std::vector<ScanRays> line_rays(rays ? lines : 0);
  std::vector<ScanStages> line_stages(config.time_stages ? lines : 0);
  core::parallelFor(static_cast<std::size_t>(lines), [&](std::size_t k_index) {
    embree::setFlushDenormals();
    const int k = static_cast<int>(k_index);
    const std::uint64_t stream = (config.scan_index << 20) | static_cast<std::uint64_t>(k);
    // Each noise source draws only when it is on; the isotropic one has its own stream, so
    // turning it on leaves the others' draws as they were.
    core::Rng rng(config.seed, stream), iso_rng(config.seed, stream | (1ULL << 63)),
        effects_rng(config.seed, stream | (1ULL << 62)),
        water_rng(config.seed, stream | (1ULL << 61));
    const double jitter_sigma = ns * p.mirror_jitter_rad, peak_sigma = ns * p.peak_sigma_px,
                 iso_sigma = ns * p.extra_sigma_m;
    const double t = t_start + k * p.linePeriod();
    const Eigen::Isometry3d T_ws = T_world_scanner(truth, t);
    const double theta =
        p.mirrorAngle(k) + (jitter_sigma != 0.0 ? jitter_sigma * rng.normal() : 0.0);
    LineBuffers& buf = threadBuffers();
    buf.reset(fan, rows);
    auto &origin = buf.origin, &direction = buf.direction;
    auto &occ_origin = buf.occ_origin, &occ_direction = buf.occ_direction;
    auto& occ_length = buf.occ_length;

    ScanStages stages;
    StageClock clock(config.time_stages);
    // 1. The fan through the laser port into the water (scanner-model.md §4.2-3).
    truth_geometry_.laserFan(p.laserCentral(theta), fan_weights_.data(), fan_weights_.size(), T_ws,
                             origin.data(), direction.data());
    clock.lap(stages.ms[ScanStages::kFan]);
    embree::intersectBatch(impl.top, origin.data(), direction.data(), fan, buf.hits);
    clock.lap(stages.ms[ScanStages::kLaserEmbree]);
    if (corners) {
      // The surface's shading normal in place of the facet's, interpolated over the triangle
      // from its corners with Embree's barycentrics (vertex 1 weighs u, vertex 2 v), in the
      // same (instance) frame: the returns, stripe widths and mirror directions then see the
      // curved surface the facets tessellate.
      auto& h = buf.hits;
      for (int i = 0; i < fan; ++i) {
        if (h.top[i] >= corners->size()) continue;
        const Eigen::Vector3f* c = (*corners)[h.top[i]]->data() + 3 * std::size_t{h.prim[i]};
        const Eigen::Vector3f n = (1.0f - h.u[i] - h.v[i]) * c[0] + h.u[i] * c[1] + h.v[i] * c[2];
        h.ng_x[i] = n.x();
        h.ng_y[i] = n.y();
        h.ng_z[i] = n.z();
      }
    }

    // 2. Where the camera sees each lit spot, through its port (§4.4), and its brightness.
    // Return strength (§4.5): albedo, incidence, two-way attenuation, spreading. Tested
    // first: a return too dim to detect needs no projection.
    const Eigen::Isometry3d T_sw = T_ws.inverse();
    auto& lit = buf.lit;
    auto& lit_scanner = buf.lit_scanner;
    // The brightness and position of every hit in one vectorised pass, then the bright ones.
    {
      const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R_sw = T_sw.linear();
      kernels::FanHits hits;
      hits.range = buf.hits.t.data();
      hits.surface = buf.hits.top.data();
      hits.ng_x = buf.hits.ng_x.data();
      hits.ng_y = buf.hits.ng_y.data();
      hits.ng_z = buf.hits.ng_z.data();
      kernels::fanReturns(kernels::coordinates(origin), kernels::coordinates(direction), hits,
                          surfaces, attenuation_per_m_, buf.intensity.size(), R_sw.data(),
                          T_sw.translation().data(), buf.intensity.data(),
                          kernels::coordinates(buf.world), kernels::coordinates(buf.world_scanner));
    }
    if (effects.fan_falloff_rad > 0.0)  // the fan's Gaussian profile (effect 3)
      for (int i = 0; i < fan; ++i) buf.intensity[i] *= fan_gain_[i];
    if (glossy) {
      const GlossyInputs in{effects,       attenuation_per_m_, T_ws,          truth_geometry_,
                            margin_px_,    fan_gain_.data(),   rotation_of,   albedo_of,
                            glossy_of,     impl.top,           lit_threshold, p,
                            kOcclusionEpsM};
      glossyReturns(in, direction.data(), fan, buf.hits, buf.world, buf.intensity, buf.bounces);
    }
    const ViewInputs view{T_ws, truth_geometry_, p, margin_px_, impl.top, kOcclusionEpsM};
    if (water_effects) {
      const WaterInputs in{water_,
                           effects,
                           view,
                           fan_gain_.data(),
                           px_per_m,
                           lit_threshold,
                           glow_max_ >= lit_threshold};
      waterReturns(in, origin.data(), direction.data(), fan, buf.hits, water_rng, buf.water);
    }
    // (Written by index into arrays sized for the whole fan: push_back's capacity checks
    // cost more than the copies.)
    std::size_t lit_count = 0;
    const double halo_threshold = lit_threshold / (1.0 + halo_bound_);
    for (int i = 0; i < fan; ++i) {
      if (!(buf.intensity[i] >= lit_threshold)) {  // also a degenerate normal
        // The halo (effect 6) may lift a stripe a little too faint on its own: its share
        // grows with the water path, at most 2 R + the ray's start's distance from the camera.
        if (!(water_effects && buf.intensity[i] >= halo_threshold)) continue;
        const double bound = halo_.peakShare(
            2.0 * buf.hits.t[i] + (origin[i].cast<double>() - T_ws.translation()).norm());
        if (!(buf.intensity[i] * (1.0 + bound) >= lit_threshold)) continue;
      }
      lit_scanner[lit_count] = buf.world_scanner[i];
      buf.lit_world[lit_count] = buf.world[i];
      buf.lit_intensity[lit_count] = buf.intensity[i];
      lit[lit_count++] = i;
    }
    lit.resize(lit_count);
    clock.lap(stages.ms[ScanStages::kReturns]);
    buf.pixels.resize(lit.size());
    buf.port_points.resize(lit.size());
    buf.seen.resize(lit.size());
    truth_geometry_.projectMany(lit_scanner.data(), lit.size(), buf.pixels.data(),
                                buf.port_points.data(), buf.seen.data());
    if (distorted) {
      // The lens moves each ideal pixel (effect 7); what lands off the real image is not seen.
      for (std::size_t j = 0; j < lit.size(); ++j) {
        if (!buf.seen[j]) continue;
        const auto d = throughLens(p, margin_px_, buf.pixels[j]);
        buf.seen[j] = d.has_value();
        if (d) buf.pixels[j] = *d;
      }
    }
    clock.lap(stages.ms[ScanStages::kProjection]);
    // Visibility rays only for the spots the camera would see, packed densely: Embree's
    // packets then carry no empty lanes.
    buf.to_port.resize(lit.size());
    buf.to_port_length.resize(lit.size());
    if (!lit.empty()) {
      const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R_ws = T_ws.linear();
      kernels::visibilityRays(kernels::coordinates(buf.lit_world),
                              kernels::coordinates(buf.port_points), lit.size(), R_ws.data(),
                              T_ws.translation().data(), kernels::coordinates(buf.to_port),
                              buf.to_port_length.data());
    }
    std::size_t occ_count = 0;
    for (std::size_t j = 0; j < lit.size(); ++j) {
      if (!buf.seen[j]) continue;
      buf.lit_key[j] = key_of[buf.hits.top[lit[j]]];
      occ_origin[occ_count] = buf.lit_world[j].cast<float>();
      occ_direction[occ_count] = buf.to_port[j].cast<float>();
      occ_length[occ_count] = static_cast<float>(buf.to_port_length[j]) - kOcclusionEpsM;
      ++occ_count;
    }
    clock.lap(stages.ms[ScanStages::kVisibility]);
    embree::occludedBatch(impl.top, occ_origin.data(), occ_direction.data(), occ_length.data(),
                          occ_count, kOcclusionEpsM, buf.blocked.get());
    clock.lap(stages.ms[ScanStages::kOcclusionEmbree]);

    // 3. Peak detection: per image row the strongest stripe sample, interpolated between the
    // two fan rays that bracket the row centre on one continuous surface (§4.6).
    auto& peaks = buf.peaks;
    auto& has_peak = buf.has_peak;
    // The spots that make the stripe: seen, and not in the triangulation shadow.
    const bool* blocked = buf.blocked.get();
    for (std::size_t j = 0, m = 0; j < lit.size(); ++j) {
      buf.usable[j] = 0;
      if (buf.seen[j]) buf.usable[j] = !blocked[m++];  // the visibility rays are the seen spots
    }
    const Eigen::Vector2d* pixel = buf.pixels.data();
    const Eigen::Vector3d* world = buf.lit_world.data();
    const double* intensity = buf.lit_intensity.data();
    // The stripe's width and peak in the image at each usable spot (effects 1, 3, 4); without
    // a stripe model the amplitude is the intensity.
    const double* amplitude = intensity;
    if (stripe_model) {
      if (effects.sheet_thickness_m > 0.0) {
        // Each spot's surface normal (world) and where the camera sees it from, then the
        // widths in a vectorised pass (kernels::stripeWidths; stripeSigmaPx is its plain
        // reference). The sheet's normal is the line's, in air: the fan's rays differ only
        // along the mirror axis.
        const Eigen::Vector3d sheet_normal =
            T_ws.linear() * p.laserCentral(theta).cross(truth_geometry_.fanAxis()).normalized();
        const Eigen::Vector3d camera = T_ws.translation();
        buf.normals.resize(lit.size());
        buf.views.resize(lit.size());
        for (std::size_t j = 0; j < lit.size(); ++j) {
          const int i = lit[j];
          const double* R = &rotation_of[9 * buf.hits.top[i]];
          const double gx = buf.hits.ng_x[i], gy = buf.hits.ng_y[i], gz = buf.hits.ng_z[i];
          buf.normals[j] = {R[0] * gx + R[1] * gy + R[2] * gz, R[3] * gx + R[4] * gy + R[5] * gz,
                            R[6] * gx + R[7] * gy + R[8] * gz};
          buf.views[j] = world[j] - camera;
        }
        kernels::stripeWidths(kernels::coordinates(buf.normals), kernels::coordinates(buf.views),
                              intensity, lit.size(), sheet_normal.data(), effects.stripe_sigma_px,
                              effects.sheet_thickness_m, px_per_m, buf.lit_sigma.data(),
                              buf.lit_amplitude.data());
        amplitude = buf.lit_amplitude.data();
      } else {
        std::fill(buf.lit_sigma.begin(), buf.lit_sigma.begin() + lit.size(),
                  effects.stripe_sigma_px);
      }
    }
    const double* sigma = buf.lit_sigma.data();
    // The water's light under each stripe (effect 6): the glow where the fan ray ends, and the
    // halo of the stripe's own light scattered forward over its laser and camera paths.
    if (water_effects && water_.scattering_per_m > 0.0) {
      auto& w = buf.water_glow;
      w.direction.resize(lit.size());
      w.path.resize(lit.size());
      w.gain.resize(lit.size());
      w.intensity.resize(lit.size());
      for (std::size_t j = 0; j < lit.size(); ++j) {
        const int i = lit[j];
        // (Unit already: the fan's rays are, to float precision, and a rotation keeps it.)
        w.direction[j] = T_sw.linear() * direction[i].cast<double>();
        w.path[j] = buf.hits.t[i];
        w.gain[j] = fan_gain_[i];
      }
      glowMany(water_, effects.stripe_sigma_px, px_per_m, lit_scanner.data(), w.direction.data(),
               w.path.data(), w.gain.data(), lit.size(), w.intensity.data(), buf.lit_slope.data(),
               w.scratch);
      for (std::size_t j = 0; j < lit.size(); ++j) {
        // (The stripe's own width would widen the halo's image to sqrt(s^2 + s_h^2) instead of
        // sqrt(s0^2 + s_h^2): under 0.1 % for a halo of tens of pixels; the table takes s0.)
        const double halo_share = halo_.peakShare(w.path[j] + buf.to_port_length[j]);
        buf.lit_pedestal[j] = w.intensity[j] + intensity[j] * halo_share;
      }
    } else if (water_effects) {  // particles alone: nothing under the stripes
      std::fill(buf.lit_pedestal.begin(), buf.lit_pedestal.begin() + lit.size(), 0.0);
      std::fill(buf.lit_slope.begin(), buf.lit_slope.begin() + lit.size(), 0.0);
    }
    const double* pedestal = buf.lit_pedestal.data();
    const double* slope = buf.lit_slope.data();
    int row_lo = rows, row_hi = -1;  // of the rows given a peak
    auto claim = [&](int row) -> RowPeak& {
      if (!has_peak[row]) {
        has_peak[row] = 1;
        row_lo = std::min(row_lo, row);
        row_hi = std::max(row_hi, row);
      }
      return peaks[row];
    };
    // Pairs of neighbouring fan rays, both usable, on one surface, with no depth edge between
    // (peakSpans, vectorised over the lit spots).
    if (lit.size() > 1)
      kernels::peakSpans(pixel->data(), world->data(), lit.size(), rows, kMaxRowGapPx,
                         kMaxPointGapM, buf.span_ok.data(), buf.row_begin.data(),
                         buf.row_end.data());
    for (std::size_t j = 0; j + 1 < lit.size(); ++j) {
      const int i = lit[j];
      if (!buf.usable[j] || !buf.usable[j + 1] || lit[j + 1] != i + 1) continue;
      const Eigen::Vector2d &pa = pixel[j], &pb = pixel[j + 1];
      const double dv = pb.y() - pa.y();
      const int row_end = static_cast<int>(buf.row_end[j]);
      if (buf.lit_key[j] != buf.lit_key[j + 1] || buf.span_ok[j] == 0.0) {
        // A depth edge (or two surfaces) between neighbouring fan rays: the rows between see
        // both stripes, blurred (effect 3). Each surface lights its side of the edge (taken
        // halfway); where the two stripes overlap in a row (closer than two widths: their sum
        // has one maximum) the detector finds one peak at their centroid, a mixed return;
        // where they do not, it takes the stronger. Only rows within two blur widths of the
        // edge mix: farther ones belong to one surface's own stripe.
        if (!effects.mixed_returns || std::abs(dv) < 1e-12) continue;
        const double v_mid = 0.5 * (pa.y() + pb.y());
        const double s_row = effects.stripe_sigma_px, sa = sigma[j], sb = sigma[j + 1];
        const bool overlap = std::abs(pa.x() - pb.x()) <= 2.0 * std::max(sa, sb);
        for (int row = static_cast<int>(buf.row_begin[j]); row < row_end; ++row) {
          const double y = row + 0.5;
          if (std::abs(y - v_mid) > 2.0 * effects.stripe_sigma_px) continue;
          const double wa = standardNormalCdf((dv > 0 ? v_mid - y : y - v_mid) / s_row);
          const double aa = amplitude[j] * wa, ab = amplitude[j + 1] * (1.0 - wa);
          const bool a_stronger = aa >= ab;
          double u = a_stronger ? pa.x() : pb.x(), row_amplitude = std::max(aa, ab);
          if (overlap) {
            const double ea = aa * sa, eb = ab * sb;  // the stripes' light in the row
            u = (ea * pa.x() + eb * pb.x()) / (ea + eb);
            row_amplitude = aa * std::exp(-0.5 * std::pow((u - pa.x()) / sa, 2)) +
                            ab * std::exp(-0.5 * std::pow((u - pb.x()) / sb, 2));
          }
          RowPeak& peak = peaks[row];
          if (has_peak[row] && peak.amplitude >= row_amplitude) continue;
          claim(row);
          const std::size_t s_j = a_stronger ? j : j + 1;
          const double w = (y - pa.y()) / dv;
          peak.u = u;
          peak.amplitude = row_amplitude;
          peak.intensity = intensity[s_j];
          peak.sigma_px = std::max(sa, sb);
          peak.world = world[s_j];  // a mixed return lies on no surface: its stronger part's
          peak.key = buf.lit_key[s_j];
          peak.pedestal = water_effects ? pedestal[s_j] : 0.0;
          peak.slope = water_effects ? slope[s_j] : 0.0;
          peak.tan_alpha = fan_tan_[i] + w * (fan_tan_[i + 1] - fan_tan_[i]);
        }
        continue;
      }
      for (int row = static_cast<int>(buf.row_begin[j]); row < row_end; ++row) {
        const double w = (row + 0.5 - pa.y()) / dv;
        const double row_amplitude = amplitude[j] + w * (amplitude[j + 1] - amplitude[j]);
        RowPeak& peak = peaks[row];
        if (has_peak[row] && peak.amplitude >= row_amplitude) continue;
        claim(row);
        peak.u = pa.x() + w * (pb.x() - pa.x());
        peak.amplitude = row_amplitude;
        peak.intensity =
            stripe_model ? intensity[j] + w * (intensity[j + 1] - intensity[j]) : row_amplitude;
        if (stripe_model) peak.sigma_px = sigma[j] + w * (sigma[j + 1] - sigma[j]);
        if (water_effects) {
          peak.pedestal = pedestal[j] + w * (pedestal[j + 1] - pedestal[j]);
          peak.slope = slope[j] + w * (slope[j + 1] - slope[j]);
        }
        peak.world = world[j] + w * (world[j + 1] - world[j]);
        peak.key = buf.lit_key[j];
        peak.tan_alpha = fan_tan_[i] + w * (fan_tan_[i + 1] - fan_tan_[i]);
      }
    }
    // Second bounces (effect 5): each visible landing is a spot of its own in its row; the
    // detector takes the row's strongest light, whichever surface it came from.
    if (glossy)
      for (std::size_t k = 0; k < buf.bounces.spots.size(); ++k) {
        const auto& b = buf.bounces.spots[k];
        const int row = static_cast<int>(std::floor(buf.bounces.views.pixels[k].y()));
        if (row < 0 || row >= rows) continue;
        RowPeak& peak = peaks[row];
        if (has_peak[row] && peak.amplitude >= b.intensity) continue;
        claim(row);
        peak.u = buf.bounces.views.pixels[k].x();
        peak.amplitude = b.intensity;
        peak.intensity = b.intensity;
        peak.sigma_px = effects.stripe_sigma_px;
        peak.pedestal = peak.slope = 0.0;
        peak.world = b.world;
        peak.key = key_of[b.surface];
        peak.tan_alpha = fan_tan_[b.fan];
      }
    // The water's false peaks (effect 6): the glow's brightest pixel, particles in the sheet.
    // The detector compares what the pixels hold, stripe and pedestal together.
    if (water_effects)
      for (const WaterLine::Spot& w : buf.water.spots) {
        const int row = static_cast<int>(std::floor(w.pixel.y()));
        if (row < 0 || row >= rows) continue;
        RowPeak& peak = peaks[row];
        if (has_peak[row] && peak.amplitude + peak.pedestal >= w.intensity) continue;
        claim(row);
        peak.u = w.pixel.x();
        peak.amplitude = peak.intensity = w.intensity;
        peak.sigma_px = effects.stripe_sigma_px;
        peak.pedestal = peak.slope = 0.0;
        peak.world = w.world;
        peak.key = 0;  // water: no surface, label 0
        peak.tan_alpha = fan_tan_[w.fan];
      }
    // The rows with a peak, in order (the noise draws go row by row).
    for (int row = row_lo; row <= row_hi; ++row)
      if (has_peak[row]) buf.peak_rows.push_back(row);

    clock.lap(stages.ms[ScanStages::kPeaks]);
    // 4. Measurement noise, reconstruction (§4.7) and assembly in the start frame (§6).
    Eigen::Isometry3d T_line_to_ref = Eigen::Isometry3d::Identity();
    if (config.deskew == Deskew::kTruth) T_line_to_ref = true_ref_inv * T_ws;
    if (config.deskew == Deskew::kPose)
      T_line_to_ref = assumed_ref_inv * T_world_scanner(*assumed, t);
    core::LabelledCloud& out = per_line[k];
    out.reserve(buf.peak_rows.size());
    // The search for each row's fan angle starts at the angle of the light that made the
    // peak; the root it finds does not depend on the start, only its length does.
    auto& measured = buf.measured;
    auto& guesses = buf.guesses;
    auto& reconstructed = buf.reconstructed;
    // One draw per row, row by row.
    const std::size_t peak_count = buf.peak_rows.size();
    auto& draws = buf.draws;
    draws.resize(peak_count);
    if (peak_sigma != 0.0) {
      rng.normals(draws.data(), peak_count);
    } else {
      std::fill(draws.begin(), draws.end(), 0.0);
    }
    measured.resize(peak_count);
    buf.measured_row.resize(peak_count);
    guesses.resize(peak_count);
    // The effects' noise: one standard normal per row, drawn in bulk like the peak noise.
    auto& effect_draws = buf.effect_draws;
    if (stripe_model) {
      effect_draws.resize(peak_count);
      effects_rng.normals(effect_draws.data(), peak_count);
    }
    std::size_t found = 0;
    for (std::size_t j = 0; j < peak_count; ++j) {
      const int row = buf.peak_rows[j];
      const RowPeak& peak = peaks[row];
      double u = peak.u + peak_sigma * draws[j];
      if (stripe_model) {
        // Camera noise (Cramer-Rao bound of the stripe's position, effects 1 and 4) and
        // speckle (effect 2), independent; then whether the peak clears the threshold at all.
        // The water's pedestal (effect 6) fills the pixels before the stripe does, and its
        // slope moves the stripe's maximum (peakShiftPx; NaN: the stripe is drowned).
        const double ped = water_effects ? peak.pedestal : 0.0;
        const double clip = effects.saturation > 0.0 ? effects.saturation - ped : 0.0;
        if (effects.saturation > 0.0 && !(clip > 0.0)) continue;  // the row is all saturated
        if (water_effects && peak.slope != 0.0) {
          const double shift = peakShiftPx(peak.slope, peak.sigma_px, peak.amplitude);
          if (!std::isfinite(shift)) continue;
          u += shift;
        }
        const double signal = signalSigmaPx(peak.amplitude, peak.sigma_px, clip, noise_floor);
        u += std::sqrt(signal * signal + speckle_sigma * speckle_sigma) * effect_draws[j];
        const double seen_amplitude = effects.saturation > 0.0
                                          ? std::min(peak.amplitude + ped, effects.saturation)
                                          : peak.amplitude + ped;
        const double p_detect =
            detectionProbability(seen_amplitude, p.detection_threshold, noise_floor);
        if (p_detect < 1.0 && !(effects_rng.uniform() < p_detect)) continue;
      }
      measured[found] = Eigen::Vector2d(u, row + 0.5);
      buf.measured_row[found] = row;
      guesses[found++] = peak.tan_alpha;
    }
    measured.resize(found);
    guesses.resize(found);
    if (distorted) {
      // The reconstruction removes the distortion it was calibrated for (kernels::undistort,
      // with undistortNormalized where its five Newton steps were not enough).
      auto &xd = buf.distorted, &x = buf.undistorted;
      xd.resize(found);
      x.resize(found);
      buf.undistorted_ok.resize(found);
      for (std::size_t j = 0; j < found; ++j) xd[j] = toNormalized(p, measured[j]);
      kernels::undistort(believed_distortion_.data(), kernels::coordinates(xd), found,
                         kernels::coordinates(x), buf.undistorted_ok.data());
      std::size_t kept = 0;
      for (std::size_t j = 0; j < found; ++j) {
        const Eigen::Vector2d n =
            buf.undistorted_ok[j] != 0.0 ? x[j] : undistortNormalized(believed_distortion_, xd[j]);
        if (!n.allFinite()) continue;
        measured[kept] = toPixel(p, n);
        buf.measured_row[kept] = buf.measured_row[j];
        guesses[kept++] = guesses[j];
      }
      measured.resize(kept);
      guesses.resize(kept);
    }
    clock.lap(stages.ms[ScanStages::kNoise]);
    reconstructed.resize(measured.size());
    reconstructor_->reconstructMany(measured.data(), guesses.data(), measured.size(), k,
                                    reconstructed.data());
    clock.lap(stages.ms[ScanStages::kReconstruction]);
    for (std::size_t j = 0; j < measured.size(); ++j) {
      const RowPeak& peak = peaks[static_cast<std::size_t>(buf.measured_row[j])];
      auto& X = reconstructed[j];
      if (!X || !X->allFinite()) continue;
      if (iso_sigma != 0.0)
        *X += iso_sigma * Eigen::Vector3d(iso_rng.normal(), iso_rng.normal(), iso_rng.normal());
      const Eigen::Vector3d x_ref = T_line_to_ref * *X;
      const Eigen::Vector3d g_ref = true_ref_inv * peak.world;
      core::LabelledPoint& q = out.emplace_back();  // filled in place (reserved above)
      q.x = static_cast<float>(x_ref.x());
      q.y = static_cast<float>(x_ref.y());
      q.z = static_cast<float>(x_ref.z());
      q.intensity = static_cast<float>(
          effects.saturation > 0.0 ? std::min(peak.intensity, effects.saturation) : peak.intensity);
      q.label = static_cast<std::uint32_t>(peak.key >> 32);
      q.instance = static_cast<std::uint32_t>(peak.key);
      q.line = static_cast<std::uint32_t>(k);
      q.t = static_cast<float>(t - t_start);
      q.gx = static_cast<float>(g_ref.x());
      q.gy = static_cast<float>(g_ref.y());
      q.gz = static_cast<float>(g_ref.z());
    }
    clock.lap(stages.ms[ScanStages::kOutput]);
    if (config.time_stages) line_stages[k] = stages;
    if (rays) {
      ScanRays& r = line_rays[k];
      r.laser_origin = origin;
      r.laser_direction = direction;
      for (std::size_t m = 0; m < occ_count; ++m)
        if (occ_length[m] > 0.0f) {
          r.occlusion_origin.push_back(occ_origin[m]);
          r.occlusion_direction.push_back(occ_direction[m]);
          r.occlusion_length.push_back(occ_length[m]);
        }
      if (glossy) {  // the second bounces' rays and their visibility rays
        r.bounce_origin = buf.bounces.origin;
        r.bounce_direction = buf.bounces.direction;
        recordVisibilityRays(buf.bounces.views, r);
      }
      if (water_effects) recordVisibilityRays(buf.water.views, r);
    }
  });

  // The lines in order, copied in parallel (a scan is several megabytes).
  std::vector<std::size_t> offset(static_cast<std::size_t>(lines) + 1, 0);
  for (int k = 0; k < lines; ++k) offset[k + 1] = offset[k] + per_line[k].size();
  result.points.resize(offset.back());
  core::parallelFor(static_cast<std::size_t>(lines), [&](std::size_t k) {
    std::copy(per_line[k].begin(), per_line[k].end(), result.points.begin() + offset[k]);
  });
  for (const ScanStages& s : line_stages) result.stages += s;
  result.laser_rays = static_cast<std::size_t>(lines) * static_cast<std::size_t>(fan);
  if (rays) {
    for (auto& r : line_rays) {
      auto append = [](auto& to, const auto& from) {
        to.insert(to.end(), from.begin(), from.end());
      };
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
  return result;
}

}  // namespace pipescan::sim
