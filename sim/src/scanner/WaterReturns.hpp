#pragma once

// Effect 6 of the sensor effects (WaterScattering.hpp): what the water adds to a line's image,
// the glow of the lit water along each fan ray and the particles that cross the sheet.

#include <Eigen/Geometry>
#include <vector>

#include "VisibleSpots.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/sim/scanner/ScannerProfile.hpp"
#include "pipescan/sim/scanner/SensorEffects.hpp"
#include "pipescan/sim/scene/Scene.hpp"
#include "scene/Embree.hpp"

namespace pipescan::sim {

// What effect 6 needs of the scan and the line.
struct WaterInputs {
  const Water& water;
  const SensorEffects& effects;
  const ViewInputs& view;
  const double* fan_gain;  // the fan's relative intensity, by fan ray
  double px_per_rad;       // the camera's focal length in water (fx n_water)
  double lit_threshold;    // dimmer false peaks are not kept
  bool glow_peaks;         // the glow may be bright enough for a false peak (brightestGlow)
};

// The brightest glow the camera sees along any fan ray of any line in open water (up to 10 m),
// from every 8th line and 16th fan ray: when it is under the threshold (all but the most
// turbid water) the glow gives no false peak and is not searched line by line.
double brightestGlow(const Water& water, const SensorEffects& effects,
                     const ScannerGeometry& geometry, double px_per_rad);

// A line's water returns and its working arrays (kept per thread: lines do not allocate).
struct WaterLine {
  struct Spot {
    int fan = 0;                                      // the fan ray that lit it
    Eigen::Vector3d world = Eigen::Vector3d::Zero();  // where it is
    Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
    double intensity = 0;    // its peak
    double path_m = 0;       // along the fan ray
    double sheet_share = 0;  // of the fan ray's light a particle intercepts (0: the glow)
  };
  std::vector<Spot> spots;  // false peaks the camera sees (the glow's, particles)
  std::vector<Spot> candidates;
  std::vector<Eigen::Vector3d> candidate_world;
  std::vector<double> cumulative, spacing;  // particles: expected count, fan ray angle
  SpotViews views;
};

// Most particles one line's sheet may hold (expected): past it a scan would take minutes and
// its particles' arrays gigabytes.
inline constexpr double kMaxParticlesPerLine = 1e5;

// Refuses (InputError naming the scene file and the key) water whose particles would put more
// than kMaxParticlesPerLine in one line's sheet: at most the density times the fan's angle,
// the sheet's thickness plus a particle's, and half the square of the longest ray (the tank's
// diagonal, or the 10 m a ray that hits nothing is followed).
void checkParticleLoad(const Scene& scene, const ScannerProfile& profile);

// Effect 6's false peaks on one line of `fan` rays (origin and direction in water, world frame;
// a zero direction where the port reflects the ray totally), with their hits: the glow's
// brightest pixel on each ray where in.glow_peaks, and particles, a Poisson number in the
// sheet's volume in front of the hits (from `rng`), each a Lambert sphere lit by its fan ray
// (particleIntensity). Those the camera sees and bright enough end in out.spots.
void waterReturns(const WaterInputs& in, const Eigen::Vector3f* origin,
                  const Eigen::Vector3f* direction, int fan, const embree::BatchHits& hits,
                  core::Rng& rng, WaterLine& out);

}  // namespace pipescan::sim
