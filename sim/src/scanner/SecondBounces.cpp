#include "SecondBounces.hpp"

#include <algorithm>
#include <cmath>

#include "ScanKernels.hpp"

namespace pipescan::sim {
namespace {

// Offset of a mirror-reflected ray from the surface it leaves.
constexpr double kBounceOffsetM = 1e-4;

}  // namespace

void glossyReturns(const GlossyInputs& in, const Eigen::Vector3f* direction, int fan,
                   const embree::BatchHits& hits, const std::vector<Eigen::Vector3d>& world,
                   std::vector<double>& intensity, SecondBounces& out) {
  const SensorEffects& e = in.effects;
  const double rho = e.pvc_specular, m = e.pvc_gloss;
  const Eigen::Vector3d camera = in.T_ws.translation();
  const std::size_t surfaces = in.albedo_of.size();
  out.spots.clear();
  out.origin.clear();
  out.direction.clear();
  out.views.clear();
  for (int i = 0; i < fan; ++i) {
    const unsigned surface = hits.top[i];
    if (surface >= surfaces || !in.glossy_of[surface] || !std::isfinite(intensity[i])) continue;
    const double* R = &in.rotation_of[9 * surface];
    const double gx = hits.ng_x[i], gy = hits.ng_y[i], gz = hits.ng_z[i];
    Eigen::Vector3d n(R[0] * gx + R[1] * gy + R[2] * gz, R[3] * gx + R[4] * gy + R[5] * gz,
                      R[6] * gx + R[7] * gy + R[8] * gz);
    if (!(n.squaredNorm() > 0.0)) continue;
    n.normalize();
    const Eigen::Vector3d d = direction[i].cast<double>();
    if (d.dot(n) > 0.0) n = -n;  // the side the light came from
    const Eigen::Vector3d r = d - 2.0 * d.dot(n) * n;
    const Eigen::Vector3d& hit = world[i];
    // The mirror share at this incidence (Schlick's approximation of Fresnel's law), taken
    // from the diffuse part.
    const double grazing = 1.0 - std::abs(d.dot(n)), g2 = grazing * grazing;
    const double mirror = rho + (1.0 - rho) * g2 * g2 * grazing;
    const double cos_lobe = std::max(0.0, r.dot((camera - hit).normalized()));
    intensity[i] *=
        1.0 - mirror + mirror * (m + 2.0) / (2.0 * in.albedo_of[surface]) * std::pow(cos_lobe, m);
    SecondBounces::Bounce b;
    b.fan = i;
    b.path_m = hits.t[i];
    b.intensity = mirror;
    out.spots.push_back(b);
    out.origin.push_back((hit + kBounceOffsetM * n).cast<float>());
    out.direction.push_back(r.cast<float>());
  }
  if (out.spots.empty()) return;
  embree::intersectBatch(in.top, out.origin.data(), out.direction.data(), out.spots.size(),
                         out.hits);
  std::size_t kept = 0;
  out.exponent.clear();
  out.factor.clear();
  for (std::size_t k = 0; k < out.spots.size(); ++k) {
    const unsigned surface = out.hits.top[k];
    if (surface >= surfaces) continue;
    const Eigen::Vector3d r = out.direction[k].cast<double>();
    const double R2 = out.hits.t[k];
    const Eigen::Vector3d landing = out.origin[k].cast<double>() + R2 * r;
    const double* R = &in.rotation_of[9 * surface];
    const double gx = out.hits.ng_x[k], gy = out.hits.ng_y[k], gz = out.hits.ng_z[k];
    const Eigen::Vector3d n2(R[0] * gx + R[1] * gy + R[2] * gz, R[3] * gx + R[4] * gy + R[5] * gz,
                             R[6] * gx + R[7] * gy + R[8] * gz);
    if (!(n2.squaredNorm() > 0.0)) continue;
    SecondBounces::Bounce b = out.spots[k];
    const double path = b.path_m + R2;
    b.world = landing;
    b.surface = surface;
    b.intensity *= in.albedo_of[surface] * std::abs(r.dot(n2.normalized())) / (path * path) *
                   in.fan_gain[b.fan];
    out.exponent.push_back(-in.attenuation_per_m * (path + (landing - camera).norm()));
    out.spots[kept++] = b;
  }
  out.spots.resize(kept);
  out.factor.resize(kept);
  kernels::exponential(out.exponent.data(), kept, out.factor.data());
  // Bright enough to detect, then seen by the camera (projection, the lens, visibility).
  std::size_t bright = 0;
  for (std::size_t k = 0; k < kept; ++k) {
    out.spots[k].intensity *= out.factor[k];
    if (out.spots[k].intensity >= in.lit_threshold) out.spots[bright++] = out.spots[k];
  }
  out.spots.resize(bright);
  out.landings.resize(bright);
  for (std::size_t k = 0; k < bright; ++k) out.landings[k] = out.spots[k].world;
  const ViewInputs view{in.T_ws, in.geometry, in.profile, in.margin, in.top, in.occlusion_eps_m};
  visibleSpots(view, out.landings.data(), bright, out.views);
  for (std::size_t k = 0; k < out.views.index.size(); ++k)
    out.spots[k] = out.spots[out.views.index[k]];
  out.spots.resize(out.views.index.size());
}

}  // namespace pipescan::sim
