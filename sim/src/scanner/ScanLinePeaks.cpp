// A line's fourth stage, peak detection (§4.6): per image row the strongest stripe sample,
// interpolated between the two fan rays that bracket the row centre on one continuous surface;
// then the light no first hit made (second bounces, the water), where it outshines the stripe.
#include <algorithm>
#include <cmath>

#include "ScanLine.hpp"

namespace pipescan::sim {

using scanline::claimRow;
using scanline::RowPeak;

void Scanner::stripeProfiles(const Context& ctx, Line& line, Buffers& buf) const {
  const auto& lit = buf.lit;
  const auto& effects = ctx.effects;
  // The stripe's width and peak in the image at each usable spot (effects 1, 3, 4); without
  // a stripe model the amplitude is the intensity.
  if (ctx.stripe_model) {
    if (effects.sheet_thickness_m > 0.0) {
      // Each spot's surface normal (world) and where the camera sees it from, then the
      // widths in a vectorised pass (kernels::stripeWidths; stripeSigmaPx is its plain
      // reference). The sheet's normal is the line's, in air: the fan's rays differ only
      // along the mirror axis.
      const Eigen::Vector3d sheet_normal =
          line.T_ws.linear() *
          ctx.p.laserCentral(line.theta).cross(truth_geometry_.fanAxis()).normalized();
      const Eigen::Vector3d camera = line.T_ws.translation();
      buf.normals.resize(lit.size());
      buf.views.resize(lit.size());
      for (std::size_t j = 0; j < lit.size(); ++j) {
        const int i = lit[j];
        const double* R = &ctx.rotation_of[9 * buf.hits.top[i]];
        const double gx = buf.hits.ng_x[i], gy = buf.hits.ng_y[i], gz = buf.hits.ng_z[i];
        buf.normals[j] = {R[0] * gx + R[1] * gy + R[2] * gz, R[3] * gx + R[4] * gy + R[5] * gz,
                          R[6] * gx + R[7] * gy + R[8] * gz};
        buf.views[j] = buf.lit_world[j] - camera;
      }
      kernels::stripeWidths(kernels::coordinates(buf.normals), kernels::coordinates(buf.views),
                            buf.lit_intensity.data(), lit.size(), sheet_normal.data(),
                            effects.stripe_sigma_px, effects.sheet_thickness_m, ctx.px_per_m,
                            buf.lit_sigma.data(), buf.lit_amplitude.data());
    } else {
      std::fill(buf.lit_sigma.begin(), buf.lit_sigma.begin() + lit.size(), effects.stripe_sigma_px);
    }
  }
  // The water's light under each stripe (effect 6): the glow where the fan ray ends, and the
  // halo of the stripe's own light scattered forward over its laser and camera paths.
  if (ctx.water_effects && water_.scattering_per_m > 0.0) {
    auto& w = buf.water_glow;
    w.direction.resize(lit.size());
    w.path.resize(lit.size());
    w.gain.resize(lit.size());
    w.intensity.resize(lit.size());
    for (std::size_t j = 0; j < lit.size(); ++j) {
      const int i = lit[j];
      // (Unit already: the fan's rays are, to float precision, and a rotation keeps it.)
      w.direction[j] = line.T_sw.linear() * buf.direction[i].cast<double>();
      w.path[j] = buf.hits.t[i];
      w.gain[j] = fan_gain_[i];
    }
    glowMany(water_, effects.stripe_sigma_px, ctx.px_per_m, buf.lit_scanner.data(),
             w.direction.data(), w.path.data(), w.gain.data(), lit.size(), w.intensity.data(),
             buf.lit_slope.data(), w.scratch);
    for (std::size_t j = 0; j < lit.size(); ++j) {
      // (The stripe's own width would widen the halo's image to sqrt(s^2 + s_h^2) instead of
      // sqrt(s0^2 + s_h^2): under 0.1 % for a halo of tens of pixels; the table takes s0.)
      const double halo_share = halo_.peakShare(w.path[j] + buf.to_port_length[j]);
      buf.lit_pedestal[j] = w.intensity[j] + buf.lit_intensity[j] * halo_share;
    }
  } else if (ctx.water_effects) {  // particles alone: nothing under the stripes
    std::fill(buf.lit_pedestal.begin(), buf.lit_pedestal.begin() + lit.size(), 0.0);
    std::fill(buf.lit_slope.begin(), buf.lit_slope.begin() + lit.size(), 0.0);
  }
}

namespace {

// A depth edge (or two surfaces) between neighbouring fan rays j and j + 1: the rows between
// see both stripes, blurred (effect 3). Each surface lights its side of the edge (taken
// halfway); where the two stripes overlap in a row (closer than two widths: their sum has one
// maximum) the detector finds one peak at their centroid, a mixed return; where they do not,
// it takes the stronger. Only rows within two blur widths of the edge mix: farther ones
// belong to one surface's own stripe.
void mixedReturns(const scanline::ScanContext& ctx, const std::vector<double>& fan_tan,
                  const double* amplitude, std::size_t j, scanline::LineState& line,
                  scanline::LineBuffers& buf) {
  const auto& effects = ctx.effects;
  const int i = buf.lit[j];
  const Eigen::Vector2d &pa = buf.pixels[j], &pb = buf.pixels[j + 1];
  const double dv = pb.y() - pa.y();
  if (!effects.mixed_returns || std::abs(dv) < 1e-12) return;
  const double* sigma = buf.lit_sigma.data();
  const double v_mid = 0.5 * (pa.y() + pb.y());
  const double s_row = effects.stripe_sigma_px, sa = sigma[j], sb = sigma[j + 1];
  const bool overlap = std::abs(pa.x() - pb.x()) <= 2.0 * std::max(sa, sb);
  const int row_end = static_cast<int>(buf.row_end[j]);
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
    RowPeak& peak = buf.peaks[row];
    if (buf.has_peak[row] && peak.amplitude >= row_amplitude) continue;
    claimRow(buf, line, row);
    const std::size_t s_j = a_stronger ? j : j + 1;
    const double w = (y - pa.y()) / dv;
    peak.u = u;
    peak.amplitude = row_amplitude;
    peak.intensity = buf.lit_intensity[s_j];
    peak.sigma_px = std::max(sa, sb);
    peak.world = buf.lit_world[s_j];  // a mixed return lies on no surface: its stronger part's
    peak.key = buf.lit_key[s_j];
    peak.pedestal = ctx.water_effects ? buf.lit_pedestal[s_j] : 0.0;
    peak.slope = ctx.water_effects ? buf.lit_slope[s_j] : 0.0;
    peak.tan_alpha = fan_tan[i] + w * (fan_tan[i + 1] - fan_tan[i]);
  }
}

}  // namespace

void Scanner::detectPeaks(const Context& ctx, Line& line, Buffers& buf) const {
  const auto& lit = buf.lit;
  const Eigen::Vector2d* pixel = buf.pixels.data();
  const Eigen::Vector3d* world = buf.lit_world.data();
  const double* intensity = buf.lit_intensity.data();
  const double* amplitude = ctx.stripe_model && ctx.effects.sheet_thickness_m > 0.0
                                ? buf.lit_amplitude.data()
                                : intensity;
  const double* sigma = buf.lit_sigma.data();
  const double* pedestal = buf.lit_pedestal.data();
  const double* slope = buf.lit_slope.data();
  line.row_lo = ctx.rows;
  line.row_hi = -1;
  // Pairs of neighbouring fan rays, both usable, on one surface, with no depth edge between
  // (peakSpans, vectorised over the lit spots).
  if (lit.size() > 1)
    kernels::peakSpans(pixel->data(), world->data(), lit.size(), ctx.rows, scanline::kMaxRowGapPx,
                       scanline::kMaxPointGapM, buf.span_ok.data(), buf.row_begin.data(),
                       buf.row_end.data());
  for (std::size_t j = 0; j + 1 < lit.size(); ++j) {
    const int i = lit[j];
    if (!buf.usable[j] || !buf.usable[j + 1] || lit[j + 1] != i + 1) continue;
    if (buf.lit_key[j] != buf.lit_key[j + 1] || buf.span_ok[j] == 0.0) {
      mixedReturns(ctx, fan_tan_, amplitude, j, line, buf);
      continue;
    }
    const Eigen::Vector2d &pa = pixel[j], &pb = pixel[j + 1];
    const double dv = pb.y() - pa.y();
    const int row_end = static_cast<int>(buf.row_end[j]);
    for (int row = static_cast<int>(buf.row_begin[j]); row < row_end; ++row) {
      const double w = (row + 0.5 - pa.y()) / dv;
      const double row_amplitude = amplitude[j] + w * (amplitude[j + 1] - amplitude[j]);
      RowPeak& peak = buf.peaks[row];
      if (buf.has_peak[row] && peak.amplitude >= row_amplitude) continue;
      claimRow(buf, line, row);
      peak.u = pa.x() + w * (pb.x() - pa.x());
      peak.amplitude = row_amplitude;
      peak.intensity =
          ctx.stripe_model ? intensity[j] + w * (intensity[j + 1] - intensity[j]) : row_amplitude;
      if (ctx.stripe_model) peak.sigma_px = sigma[j] + w * (sigma[j + 1] - sigma[j]);
      if (ctx.water_effects) {
        peak.pedestal = pedestal[j] + w * (pedestal[j + 1] - pedestal[j]);
        peak.slope = slope[j] + w * (slope[j + 1] - slope[j]);
      }
      peak.world = world[j] + w * (world[j + 1] - world[j]);
      peak.key = buf.lit_key[j];
      peak.tan_alpha = fan_tan_[i] + w * (fan_tan_[i + 1] - fan_tan_[i]);
    }
  }
}

void Scanner::falsePeaks(const Context& ctx, Line& line, Buffers& buf) const {
  const int rows = ctx.rows;
  const auto& effects = ctx.effects;
  // Second bounces (effect 5): each visible landing is a spot of its own in its row; the
  // detector takes the row's strongest light, whichever surface it came from.
  if (ctx.glossy)
    for (std::size_t k = 0; k < buf.bounces.spots.size(); ++k) {
      const auto& b = buf.bounces.spots[k];
      const int row = static_cast<int>(std::floor(buf.bounces.views.pixels[k].y()));
      if (row < 0 || row >= rows) continue;
      RowPeak& peak = buf.peaks[row];
      if (buf.has_peak[row] && peak.amplitude >= b.intensity) continue;
      claimRow(buf, line, row);
      peak.u = buf.bounces.views.pixels[k].x();
      peak.amplitude = b.intensity;
      peak.intensity = b.intensity;
      peak.sigma_px = effects.stripe_sigma_px;
      peak.pedestal = peak.slope = 0.0;
      peak.world = b.world;
      peak.key = ctx.key_of[b.surface];
      peak.tan_alpha = fan_tan_[b.fan];
    }
  // The water's false peaks (effect 6): the glow's brightest pixel, particles in the sheet.
  // The detector compares what the pixels hold, stripe and pedestal together.
  if (ctx.water_effects)
    for (const WaterLine::Spot& w : buf.water.spots) {
      const int row = static_cast<int>(std::floor(w.pixel.y()));
      if (row < 0 || row >= rows) continue;
      RowPeak& peak = buf.peaks[row];
      if (buf.has_peak[row] && peak.amplitude + peak.pedestal >= w.intensity) continue;
      claimRow(buf, line, row);
      peak.u = w.pixel.x();
      peak.amplitude = peak.intensity = w.intensity;
      peak.sigma_px = effects.stripe_sigma_px;
      peak.pedestal = peak.slope = 0.0;
      peak.world = w.world;
      peak.key = 0;  // water: no surface, label 0
      peak.tan_alpha = fan_tan_[w.fan];
    }
  // The rows with a peak, in order (the noise draws go row by row).
  for (int row = line.row_lo; row <= line.row_hi; ++row)
    if (buf.has_peak[row]) buf.peak_rows.push_back(row);
  line.clock.lap(line.stages.ms[ScanStages::kPeaks]);
}

}  // namespace pipescan::sim
