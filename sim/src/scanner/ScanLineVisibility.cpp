// A line's third stage: where the camera sees each lit spot, through its port (§4.4) and lens
// (effect 7), and whether the path from the spot to the port is clear (the triangulation
// shadow).
#include "Lens.hpp"
#include "ScanLine.hpp"

namespace pipescan::sim {

using scanline::kOcclusionEpsM;

void Scanner::seenSpots(const Context& ctx, Line& line, Buffers& buf) const {
  const auto& lit = buf.lit;
  buf.pixels.resize(lit.size());
  buf.port_points.resize(lit.size());
  buf.seen.resize(lit.size());
  truth_geometry_.projectMany(buf.lit_scanner.data(), lit.size(), buf.pixels.data(),
                              buf.port_points.data(), buf.seen.data());
  if (ctx.distorted) {
    // The lens moves each ideal pixel (effect 7); what lands off the real image is not seen.
    for (std::size_t j = 0; j < lit.size(); ++j) {
      if (!buf.seen[j]) continue;
      const auto d = throughLens(ctx.p, margin_px_, buf.pixels[j]);
      buf.seen[j] = d.has_value();
      if (d) buf.pixels[j] = *d;
    }
  }
  line.clock.lap(line.stages.ms[ScanStages::kProjection]);
  // Visibility rays only for the spots the camera would see, packed densely: Embree's
  // packets then carry no empty lanes.
  buf.to_port.resize(lit.size());
  buf.to_port_length.resize(lit.size());
  if (!lit.empty()) {
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R_ws = line.T_ws.linear();
    kernels::visibilityRays(kernels::coordinates(buf.lit_world),
                            kernels::coordinates(buf.port_points), lit.size(), R_ws.data(),
                            line.T_ws.translation().data(), kernels::coordinates(buf.to_port),
                            buf.to_port_length.data());
  }
  std::size_t occ_count = 0;
  for (std::size_t j = 0; j < lit.size(); ++j) {
    if (!buf.seen[j]) continue;
    buf.lit_key[j] = ctx.key_of[buf.hits.top[lit[j]]];
    buf.occ_origin[occ_count] = buf.lit_world[j].cast<float>();
    buf.occ_direction[occ_count] = buf.to_port[j].cast<float>();
    buf.occ_length[occ_count] = static_cast<float>(buf.to_port_length[j]) - kOcclusionEpsM;
    ++occ_count;
  }
  line.occ_count = occ_count;
  line.clock.lap(line.stages.ms[ScanStages::kVisibility]);
  embree::occludedBatch(ctx.impl.top, buf.occ_origin.data(), buf.occ_direction.data(),
                        buf.occ_length.data(), occ_count, kOcclusionEpsM, buf.blocked.get());
  line.clock.lap(line.stages.ms[ScanStages::kOcclusionEmbree]);
  // The spots that make the stripe: seen, and not in the triangulation shadow.
  const bool* blocked = buf.blocked.get();
  for (std::size_t j = 0, m = 0; j < lit.size(); ++j) {
    buf.usable[j] = 0;
    if (buf.seen[j]) buf.usable[j] = !blocked[m++];  // the visibility rays are the seen spots
  }
}

}  // namespace pipescan::sim
