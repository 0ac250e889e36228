// A line's first stage: the laser fan through its port into the water (§4.2-3), cast.
#include "ScanLine.hpp"

namespace pipescan::sim {

using scanline::LineBuffers;

void Scanner::castFan(const Context& ctx, Line& line, Buffers& buf) const {
  const int fan = static_cast<int>(fan_tan_.size());
  truth_geometry_.laserFan(ctx.p.laserCentral(line.theta), fan_weights_.data(), fan_weights_.size(),
                           line.T_ws, buf.origin.data(), buf.direction.data());
  line.clock.lap(line.stages.ms[ScanStages::kFan]);
  embree::intersectBatch(ctx.impl.top, buf.origin.data(), buf.direction.data(), fan, buf.hits);
  line.clock.lap(line.stages.ms[ScanStages::kLaserEmbree]);
  if (!ctx.corners) return;
  // The surface's shading normal in place of the facet's (effect 7b), interpolated over the
  // triangle from its corners with Embree's barycentrics (vertex 1 weighs u, vertex 2 v), in
  // the same (instance) frame: the returns, stripe widths and mirror directions then see the
  // curved surface the facets tessellate.
  auto& h = buf.hits;
  for (int i = 0; i < fan; ++i) {
    if (h.top[i] >= ctx.corners->size()) continue;
    const Eigen::Vector3f* c = (*ctx.corners)[h.top[i]]->data() + 3 * std::size_t{h.prim[i]};
    const Eigen::Vector3f n = (1.0f - h.u[i] - h.v[i]) * c[0] + h.u[i] * c[1] + h.v[i] * c[2];
    h.ng_x[i] = n.x();
    h.ng_y[i] = n.y();
    h.ng_z[i] = n.z();
  }
}

}  // namespace pipescan::sim
