// A line's first stage: the laser fan through its port into the water (§4.2-3), cast.
#include <algorithm>

#include "ScanLine.hpp"

namespace pipescan::sim {

using scanline::LineBuffers;

namespace {

// Whether a ray of the fan (a half-line from its origin) comes within `radius` of `centre`.
bool anyRayNear(const LineBuffers& buf, int fan, const Eigen::Vector3f& centre, float radius) {
  const float r2 = radius * radius;
  for (int i = 0; i < fan; ++i) {
    const Eigen::Vector3f to = centre - buf.origin[i];
    const Eigen::Vector3f& d = buf.direction[i];
    const float t = std::max(0.0f, to.dot(d) / d.squaredNorm());
    if ((to - t * d).squaredNorm() <= r2) return true;
  }
  return false;
}

}  // namespace

bool Scanner::castFan(const Context& ctx, Line& line, Buffers& buf) const {
  const int fan = static_cast<int>(fan_tan_.size());
  truth_geometry_.laserFan(ctx.p.laserCentral(line.theta), fan_weights_.data(), fan_weights_.size(),
                           line.T_ws, buf.origin.data(), buf.direction.data());
  line.clock.lap(line.stages.ms[ScanStages::kFan]);
  if (ctx.config.only_near_radius_m > 0 &&
      !anyRayNear(buf, fan, ctx.config.only_near_world.cast<float>(),
                  static_cast<float>(ctx.config.only_near_radius_m)))
    return false;
  embree::intersectBatch(ctx.impl.top, buf.origin.data(), buf.direction.data(), fan, buf.hits);
  line.clock.lap(line.stages.ms[ScanStages::kLaserEmbree]);
  if (!ctx.corners) return true;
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
  return true;
}

}  // namespace pipescan::sim
