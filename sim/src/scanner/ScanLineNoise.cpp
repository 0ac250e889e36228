// A line's fifth stage: each row's peak as the camera measures it (§4.7): the peak noise, the
// sensor effects' camera noise, speckle and detection threshold, then the lens distortion the
// reconstruction was calibrated for removed.
#include <algorithm>
#include <cmath>

#include "Lens.hpp"
#include "ScanLine.hpp"

namespace pipescan::sim {

using scanline::RowPeak;

namespace {

// The calibrated distortion removed from every measured pixel (kernels::undistort, with
// undistortNormalized where its five Newton steps were not enough); rows whose pixel does not
// come back are dropped.
void undistortPeaks(const ScannerProfile& p, const std::array<double, 4>& distortion,
                    scanline::LineBuffers& buf) {
  auto& measured = buf.measured;
  auto& guesses = buf.guesses;
  const std::size_t found = measured.size();
  auto &xd = buf.distorted, &x = buf.undistorted;
  xd.resize(found);
  x.resize(found);
  buf.undistorted_ok.resize(found);
  for (std::size_t j = 0; j < found; ++j) xd[j] = toNormalized(p, measured[j]);
  kernels::undistort(distortion.data(), kernels::coordinates(xd), found, kernels::coordinates(x),
                     buf.undistorted_ok.data());
  std::size_t kept = 0;
  for (std::size_t j = 0; j < found; ++j) {
    const Eigen::Vector2d n =
        buf.undistorted_ok[j] != 0.0 ? x[j] : undistortNormalized(distortion, xd[j]);
    if (!n.allFinite()) continue;
    measured[kept] = toPixel(p, n);
    buf.measured_row[kept] = buf.measured_row[j];
    guesses[kept++] = guesses[j];
  }
  measured.resize(kept);
  guesses.resize(kept);
}

}  // namespace

void Scanner::measurePeaks(const Context& ctx, Line& line, Buffers& buf) const {
  const auto& effects = ctx.effects;
  // The search for each row's fan angle starts at the angle of the light that made the
  // peak; the root it finds does not depend on the start, only its length does.
  auto& measured = buf.measured;
  auto& guesses = buf.guesses;
  // One draw per row, row by row.
  const std::size_t peak_count = buf.peak_rows.size();
  auto& draws = buf.draws;
  draws.resize(peak_count);
  if (line.peak_sigma != 0.0) {
    line.rng.normals(draws.data(), peak_count);
  } else {
    std::fill(draws.begin(), draws.end(), 0.0);
  }
  measured.resize(peak_count);
  buf.measured_row.resize(peak_count);
  guesses.resize(peak_count);
  // The effects' noise: one standard normal per row, drawn in bulk like the peak noise.
  auto& effect_draws = buf.effect_draws;
  if (ctx.stripe_model) {
    effect_draws.resize(peak_count);
    line.effects_rng.normals(effect_draws.data(), peak_count);
  }
  std::size_t found = 0;
  for (std::size_t j = 0; j < peak_count; ++j) {
    const int row = buf.peak_rows[j];
    const RowPeak& peak = buf.peaks[row];
    double u = peak.u + line.peak_sigma * draws[j];
    if (ctx.stripe_model) {
      // Camera noise (Cramer-Rao bound of the stripe's position, effects 1 and 4) and
      // speckle (effect 2), independent; then whether the peak clears the threshold at all.
      // The water's pedestal (effect 6) fills the pixels before the stripe does, and its
      // slope moves the stripe's maximum (peakShiftPx; NaN: the stripe is drowned).
      const double ped = ctx.water_effects ? peak.pedestal : 0.0;
      const double clip = effects.saturation > 0.0 ? effects.saturation - ped : 0.0;
      if (effects.saturation > 0.0 && !(clip > 0.0)) continue;  // the row is all saturated
      if (ctx.water_effects && peak.slope != 0.0) {
        const double shift = peakShiftPx(peak.slope, peak.sigma_px, peak.amplitude);
        if (!std::isfinite(shift)) continue;
        u += shift;
      }
      const double signal = signalSigmaPx(peak.amplitude, peak.sigma_px, clip, ctx.noise_floor);
      u += std::sqrt(signal * signal + ctx.speckle_sigma * ctx.speckle_sigma) * effect_draws[j];
      const double seen_amplitude = effects.saturation > 0.0
                                        ? std::min(peak.amplitude + ped, effects.saturation)
                                        : peak.amplitude + ped;
      const double p_detect =
          detectionProbability(seen_amplitude, ctx.p.detection_threshold, ctx.noise_floor);
      if (p_detect < 1.0 && !(line.effects_rng.uniform() < p_detect)) continue;
    }
    measured[found] = Eigen::Vector2d(u, row + 0.5);
    buf.measured_row[found] = row;
    guesses[found++] = peak.tan_alpha;
  }
  measured.resize(found);
  guesses.resize(found);
  if (ctx.distorted) undistortPeaks(ctx.p, believed_distortion_, buf);
  line.clock.lap(line.stages.ms[ScanStages::kNoise]);
}

}  // namespace pipescan::sim
