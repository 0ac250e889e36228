#pragma once
// One line of a scan, stage by stage: Scanner::scan runs these for every mirror angle, on
// whichever thread takes the line. Internal to the scanner (sim/src/scanner).

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "ScanKernels.hpp"
#include "SecondBounces.hpp"
#include "WaterReturns.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/sim/scanner/Scanner.hpp"
#include "pipescan/sim/scanner/SensorEffects.hpp"
#include "scene/RaySceneImpl.hpp"

namespace pipescan::sim::scanline {

// Offset of visibility rays from the surface and the port, so they do not hit either.
constexpr float kOcclusionEpsM = 1e-4f;
// A stripe is continuous between two fan rays only within these gaps (else a depth edge).
constexpr double kMaxRowGapPx = 4.0;
constexpr double kMaxPointGapM = 0.03;

// The strongest stripe sample of one image row (§4.6).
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

// What every line of one scan shares: the scan's request, what a ray can strike (by top-level
// geometry id, as Embree reports it) and which sensor effects are on.
struct ScanContext {
  ScanContext(const ScannerProfile& profile, const ScannerGeometry& truth_geometry,
              const Water& water, const RayScene::Impl& impl, const ScanConfig& config);

  const ScannerProfile& p;
  const RayScene::Impl& impl;
  const ScanConfig& config;
  double t_start = 0;  // the scan's start, s
  int rows = 0;
  double ns = 1.0;  // the noise scale
  std::vector<double> rotation_of, albedo_of;
  std::vector<std::uint8_t> glossy_of;  // PVC: objects and pipes (effect 5)
  std::vector<std::uint64_t> key_of;
  kernels::Surfaces surfaces;
  // Sensor effects (SensorEffects.hpp): each is skipped entirely when off, so a profile
  // without them gives the same bits as before they existed.
  const SensorEffects& effects;
  bool water_effects = false;  // effect 6
  bool stripe_model = false;
  double noise_floor = 0, speckle_sigma = 0;
  double lit_threshold = 0;  // the dimmest return that may still make a peak
  bool distorted = false, glossy = false;
  double px_per_m = 0;  // image scale of a metre at unit range in the water
  // Smooth shading normals (effect 7b), by top-level geometry and triangle corner.
  const std::vector<const std::vector<Eigen::Vector3f>*>* corners = nullptr;
};

// One line's pose, random streams and running state.
struct LineState {
  LineState(const ScanConfig& config, int line)
      : k(line),
        rng(config.seed, stream(config, line)),
        iso_rng(config.seed, stream(config, line) | (1ULL << 63)),
        effects_rng(config.seed, stream(config, line) | (1ULL << 62)),
        water_rng(config.seed, stream(config, line) | (1ULL << 61)),
        clock(config.time_stages) {}
  static std::uint64_t stream(const ScanConfig& config, int line) {
    return (config.scan_index << 20) | static_cast<std::uint64_t>(line);
  }

  int k = 0;                     // the line's index in the scan
  double t = 0;                  // when it is lit, s
  Eigen::Isometry3d T_ws, T_sw;  // T_world_scanner at t and its inverse
  double theta = 0;              // the mirror's angle, jitter included
  // Each noise source draws only when it is on; the isotropic one has its own stream, so
  // turning it on leaves the others' draws as they were.
  core::Rng rng, iso_rng, effects_rng, water_rng;
  double peak_sigma = 0, iso_sigma = 0;
  ScanStages stages;
  StageClock clock;
  std::size_t occ_count = 0;    // visibility rays cast (the seen spots)
  int row_lo = 0, row_hi = -1;  // of the rows given a peak
};

// The row's peak, marking the row as holding one.
inline RowPeak& claimRow(LineBuffers& buf, LineState& line, int row) {
  if (!buf.has_peak[row]) {
    buf.has_peak[row] = 1;
    line.row_lo = std::min(line.row_lo, row);
    line.row_hi = std::max(line.row_hi, row);
  }
  return buf.peaks[row];
}

}  // namespace pipescan::sim::scanline
