#include "VisibleSpots.hpp"

#include "Lens.hpp"
#include "ScanKernels.hpp"

namespace pipescan::sim {

void visibleSpots(const ViewInputs& in, const Eigen::Vector3d* world, std::size_t n,
                  SpotViews& out) {
  out.clear();
  const Eigen::Isometry3d T_sw = in.T_ws.inverse();
  out.scanner.resize(n);
  for (std::size_t k = 0; k < n; ++k) out.scanner[k] = T_sw * world[k];
  out.pixels.resize(n);
  out.port.resize(n);
  out.seen.resize(n);
  in.geometry.projectMany(out.scanner.data(), n, out.pixels.data(), out.port.data(),
                          out.seen.data());
  std::size_t seen = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!out.seen[k]) continue;
    Eigen::Vector2d pixel = out.pixels[k];
    if (in.profile.hasDistortion()) {
      const auto d = throughLens(in.profile, in.margin, pixel);
      if (!d) continue;
      pixel = *d;
    }
    out.index.push_back(k);
    out.pixels[seen] = pixel;
    out.port[seen] = out.port[k];
    out.scanner[seen++] = world[k];  // reused: the seen spots, world frame
  }
  out.pixels.resize(seen);
  if (seen == 0) return;
  out.to_port.resize(seen);
  out.length.resize(seen);
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R_ws = in.T_ws.linear();
  kernels::visibilityRays(kernels::coordinates(out.scanner), kernels::coordinates(out.port), seen,
                          R_ws.data(), in.T_ws.translation().data(),
                          kernels::coordinates(out.to_port), out.length.data());
  out.occ_origin.resize(seen);
  out.occ_direction.resize(seen);
  out.occ_length.resize(seen);
  for (std::size_t k = 0; k < seen; ++k) {
    out.occ_origin[k] = out.scanner[k].cast<float>();
    out.occ_direction[k] = out.to_port[k].cast<float>();
    out.occ_length[k] = static_cast<float>(out.length[k]) - in.occlusion_eps_m;
  }
  if (out.blocked_size < seen) {
    out.blocked.reset(new bool[seen]);
    out.blocked_size = seen;
  }
  embree::occludedBatch(in.top, out.occ_origin.data(), out.occ_direction.data(),
                        out.occ_length.data(), seen, in.occlusion_eps_m, out.blocked.get());
  std::size_t visible = 0;
  for (std::size_t k = 0; k < seen; ++k) {
    if (out.blocked[k]) continue;
    out.index[visible] = out.index[k];
    out.pixels[visible] = out.pixels[k];
    out.to_port[visible] = out.to_port[k];
    out.length[visible++] = out.length[k];
  }
  out.index.resize(visible);
  out.pixels.resize(visible);
  out.to_port.resize(visible);
  out.length.resize(visible);
}

}  // namespace pipescan::sim
