// A line's second stage: the return strength of every hit (§4.5: albedo, incidence, two-way
// attenuation, spreading), the glossy and water returns, and the spots bright enough to detect.
// Tested before any projection: a return too dim to detect needs none.
#include "ScanLine.hpp"

namespace pipescan::sim {

using scanline::kOcclusionEpsM;

void Scanner::litSpots(const Context& ctx, Line& line, Buffers& buf) const {
  const int fan = static_cast<int>(fan_tan_.size());
  const auto& effects = ctx.effects;
  // The brightness and position of every hit in one vectorised pass, then the bright ones.
  {
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R_sw = line.T_sw.linear();
    kernels::FanHits hits;
    hits.range = buf.hits.t.data();
    hits.surface = buf.hits.top.data();
    hits.ng_x = buf.hits.ng_x.data();
    hits.ng_y = buf.hits.ng_y.data();
    hits.ng_z = buf.hits.ng_z.data();
    kernels::fanReturns(kernels::coordinates(buf.origin), kernels::coordinates(buf.direction), hits,
                        ctx.surfaces, attenuation_per_m_, buf.intensity.size(), R_sw.data(),
                        line.T_sw.translation().data(), buf.intensity.data(),
                        kernels::coordinates(buf.world), kernels::coordinates(buf.world_scanner));
  }
  if (effects.fan_falloff_rad > 0.0)  // the fan's Gaussian profile (effect 3)
    for (int i = 0; i < fan; ++i) buf.intensity[i] *= fan_gain_[i];
  if (ctx.glossy) {
    const GlossyInputs in{effects,       attenuation_per_m_, line.T_ws,         truth_geometry_,
                          margin_px_,    fan_gain_.data(),   ctx.rotation_of,   ctx.albedo_of,
                          ctx.glossy_of, ctx.impl.top,       ctx.lit_threshold, ctx.p,
                          kOcclusionEpsM};
    glossyReturns(in, buf.direction.data(), fan, buf.hits, buf.world, buf.intensity, buf.bounces);
  }
  if (ctx.water_effects) {
    const ViewInputs view{line.T_ws,  truth_geometry_, ctx.p,
                          margin_px_, ctx.impl.top,    kOcclusionEpsM};
    const WaterInputs in{water_,
                         effects,
                         view,
                         fan_gain_.data(),
                         ctx.px_per_m,
                         ctx.lit_threshold,
                         glow_max_ >= ctx.lit_threshold};
    waterReturns(in, buf.origin.data(), buf.direction.data(), fan, buf.hits, line.water_rng,
                 buf.water);
  }
  // (Written by index into arrays sized for the whole fan: push_back's capacity checks
  // cost more than the copies.)
  std::size_t lit_count = 0;
  const double halo_threshold = ctx.lit_threshold / (1.0 + halo_bound_);
  for (int i = 0; i < fan; ++i) {
    if (!(buf.intensity[i] >= ctx.lit_threshold)) {  // also a degenerate normal
      // The halo (effect 6) may lift a stripe a little too faint on its own: its share
      // grows with the water path, at most 2 R + the ray's start's distance from the camera.
      if (!(ctx.water_effects && buf.intensity[i] >= halo_threshold)) continue;
      const double bound = halo_.peakShare(
          2.0 * buf.hits.t[i] + (buf.origin[i].cast<double>() - line.T_ws.translation()).norm());
      if (!(buf.intensity[i] * (1.0 + bound) >= ctx.lit_threshold)) continue;
    }
    buf.lit_scanner[lit_count] = buf.world_scanner[i];
    buf.lit_world[lit_count] = buf.world[i];
    buf.lit_intensity[lit_count] = buf.intensity[i];
    buf.lit[lit_count++] = i;
  }
  buf.lit.resize(lit_count);
  line.clock.lap(line.stages.ms[ScanStages::kReturns]);
}

}  // namespace pipescan::sim
