#include "WaterReturns.hpp"

#include <algorithm>
#include <cmath>

#include "pipescan/core/Error.hpp"
#include "pipescan/sim/scanner/WaterScattering.hpp"

namespace pipescan::sim {
namespace {

// The glow and the particles are followed from this range (nearer, the camera does not see the
// sheet through its port) ...
constexpr double kNearM = 0.05;
// ... to the ray's hit, or this far where it hits nothing (beyond, exp(-2 c R) leaves little).
constexpr double kOpenWaterM = 10.0;
// Samples of the glow along a ray in search of its brightest pixel, evenly in log range (it
// changes fastest near).
constexpr int kGlowSamples = 8;

double rayEnd(const embree::BatchHits& hits, int i) {
  const double t = hits.t[i];
  return std::isfinite(t) ? t : kOpenWaterM;
}

// The angle between two neighbouring unit rays of the fan: their chord (the fan's rays are
// under a milliradian apart, where chord and angle differ by 1e-8 relative).
double angleBetween(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return (a - b).cast<double>().norm();
}

// Whether the pinhole in water puts X (scanner frame) on the image, with its margin.
bool inView(const ScannerProfile& p, double px_per_rad, const Eigen::Vector3d& X) {
  if (!(X.z() > 0.0)) return false;
  const double u = p.cx_px + px_per_rad * X.x() / X.z(), v = p.cy_px + px_per_rad * X.y() / X.z();
  return u >= 0.0 && u < p.width_px && v >= 0.0 && v < p.height_px;
}

// The brightest glow on the sampled stretch [kNearM, end] of a ray, and where.
std::pair<double, double> rayMaximum(const Water& water, double sigma0, const ScannerProfile& p,
                                     double px_per_rad, const Eigen::Vector3d& o_S,
                                     const Eigen::Vector3d& d_S, double end, double gain) {
  std::pair<double, double> best{0.0, 0.0};
  if (!(end > kNearM)) return best;
  for (int k = 0; k < kGlowSamples; ++k) {
    const double t = kNearM * std::pow(end / kNearM, k / (kGlowSamples - 1.0));
    const Eigen::Vector3d X = o_S + t * d_S;
    if (!inView(p, px_per_rad, X)) continue;
    const double g = glowAt(water, sigma0, px_per_rad, X, d_S, t, gain).intensity;
    if (g > best.first) best = {g, t};
  }
  return best;
}

}  // namespace

void checkParticleLoad(const Scene& scene, const ScannerProfile& profile) {
  const Water& w = scene.water;
  if (!(w.particles_per_m3 > 0.0)) return;
  const double longest = std::max(scene.tank.size_m.norm(), kOpenWaterM);
  const double bound = w.particles_per_m3 * 2.0 * profile.fan_half_angle_rad *
                       (profile.sensor.sheet_thickness_m + w.particle_diameter_m) * 0.5 * longest *
                       longest;
  if (bound > kMaxParticlesPerLine)
    throw core::InputError(
        core::str("water: particles_per_litre ", w.particles_per_m3 / 1000, " of ",
                  w.particle_diameter_m * 1e3, " mm in a ", profile.sensor.sheet_thickness_m * 1e3,
                  " mm sheet may put ", bound, " particles in one line (at most ",
                  kMaxParticlesPerLine, "): fewer or smaller particles, or a thinner sheet"),
        scene.file.string());
}

double brightestGlow(const Water& water, const SensorEffects& effects,
                     const ScannerGeometry& geometry, double px_per_rad) {
  if (!(water.scattering_per_m > 0.0)) return 0.0;
  const ScannerProfile& p = geometry.profile();
  const Eigen::Isometry3d identity = Eigen::Isometry3d::Identity();
  const int fan = static_cast<int>(std::ceil(p.height_px * p.rays_per_row));
  std::vector<double> tangents;
  for (int i = 0; i < fan; i += 16)
    tangents.push_back(std::tan(p.fan_half_angle_rad * (2.0 * (i + 0.5) / fan - 1.0)));
  const std::vector<Eigen::Vector2d> weights = geometry.fanWeights(tangents);
  std::vector<Eigen::Vector3f> origin(tangents.size()), direction(tangents.size());
  double best = 0.0;
  for (int k = 0; k < p.lines; k += 8) {
    geometry.laserFan(p.laserCentral(p.mirrorAngle(k)), weights.data(), weights.size(), identity,
                      origin.data(), direction.data());
    for (std::size_t i = 0; i < tangents.size(); ++i) {
      if (!(direction[i].squaredNorm() > 0.0f)) continue;
      best = std::max(
          best, rayMaximum(water, effects.stripe_sigma_px, p, px_per_rad, origin[i].cast<double>(),
                           direction[i].cast<double>().normalized(), kOpenWaterM, 1.0)
                    .first);
    }
  }
  return best;
}

void waterReturns(const WaterInputs& in, const Eigen::Vector3f* origin,
                  const Eigen::Vector3f* direction, int fan, const embree::BatchHits& hits,
                  core::Rng& rng, WaterLine& out) {
  const Water& w = in.water;
  const double sigma0 = in.effects.stripe_sigma_px, c = w.attenuation_per_m;
  const auto n = static_cast<std::size_t>(fan);
  out.spots.clear();
  out.candidates.clear();
  auto usable = [&](int i) {
    return direction[i].squaredNorm() > 0.0f && rayEnd(hits, i) > kNearM;
  };
  const Eigen::Isometry3d T_sw = in.view.T_ws.inverse();

  // The glow's brightest pixel on each ray, where the glow may be bright enough at all.
  if (in.glow_peaks)
    for (int i = 0; i < fan; ++i) {
      if (!usable(i)) continue;
      const Eigen::Vector3d o_S = T_sw * origin[i].cast<double>();
      const Eigen::Vector3d d_S = (T_sw.linear() * direction[i].cast<double>()).normalized();
      const auto [g, t] = rayMaximum(w, sigma0, in.view.profile, in.px_per_rad, o_S, d_S,
                                     rayEnd(hits, i), in.fan_gain[i]);
      if (!(g >= in.lit_threshold)) continue;
      WaterLine::Spot s;
      s.fan = i;
      s.path_m = t;
      s.world = origin[i].cast<double>() + t * direction[i].cast<double>();
      s.intensity = g;
      out.candidates.push_back(s);
    }

  // Particles: Poisson in the sheet's volume in front of each hit, which grows as t dt.
  if (w.particles_per_m3 > 0.0 && fan > 1) {
    const double thickness = in.effects.sheet_thickness_m + w.particle_diameter_m;
    const double cross_section = 0.25 * M_PI * w.particle_diameter_m * w.particle_diameter_m;
    auto spacing = [&](int i) {
      return angleBetween(direction[i], direction[i + 1 < fan ? i + 1 : i - 1]);
    };
    out.cumulative.assign(n, 0.0);
    out.spacing.resize(n);
    double total = 0.0;
    for (int i = 0; i < fan; ++i) {
      if (usable(i)) {
        const double end = rayEnd(hits, i);
        out.spacing[i] = spacing(i);
        total +=
            w.particles_per_m3 * out.spacing[i] * thickness * 0.5 * (end * end - kNearM * kNearM);
      }
      out.cumulative[i] = total;
    }
    const std::uint64_t count = total > 0.0 ? rng.poisson(total) : 0;
    for (std::uint64_t k = 0; k < count; ++k) {
      const double pick = rng.uniform() * total;
      const int i =
          static_cast<int>(std::upper_bound(out.cumulative.begin(), out.cumulative.end(), pick) -
                           out.cumulative.begin());
      const double u = rng.uniform();
      if (i >= fan) continue;
      const double end = rayEnd(hits, i);
      WaterLine::Spot s;
      s.fan = i;
      s.path_m = std::sqrt(kNearM * kNearM + u * (end * end - kNearM * kNearM));
      s.world = origin[i].cast<double>() + s.path_m * direction[i].cast<double>();
      s.sheet_share = std::min(1.0, cross_section / (s.path_m * out.spacing[i] * thickness));
      out.candidates.push_back(s);
    }
  }
  if (out.candidates.empty()) {
    out.views.clear();
    return;
  }

  // What the camera sees of them, and the particles' brightness from where it sees them.
  out.candidate_world.resize(out.candidates.size());
  for (std::size_t k = 0; k < out.candidates.size(); ++k)
    out.candidate_world[k] = out.candidates[k].world;
  visibleSpots(in.view, out.candidate_world.data(), out.candidates.size(), out.views);
  for (std::size_t k = 0; k < out.views.index.size(); ++k) {
    WaterLine::Spot s = out.candidates[out.views.index[k]];
    s.pixel = out.views.pixels[k];
    if (s.sheet_share > 0.0) {
      const double r = out.views.length[k];
      const double cos_phase = std::clamp(
          -direction[s.fan].cast<double>().normalized().dot(out.views.to_port[k]), -1.0, 1.0);
      s.intensity = particleIntensity(s.sheet_share, std::acos(cos_phase), sigma0, r,
                                      std::exp(-c * (s.path_m + r))) *
                    in.fan_gain[s.fan];
    }
    if (s.intensity >= in.lit_threshold) out.spots.push_back(s);
  }
}

}  // namespace pipescan::sim
