// A line's last stage: each measured peak triangulated (§4.7) and put in the scan's start
// frame (§6), labelled with the surface it lies on.
#include <algorithm>

#include "ScanLine.hpp"

namespace pipescan::sim {

using scanline::RowPeak;

void Scanner::reconstructLine(const Context& ctx, const Eigen::Isometry3d& T_line_to_ref,
                              const Eigen::Isometry3d& true_ref_inv, Line& line, Buffers& buf,
                              core::LabelledCloud& out) const {
  const auto& effects = ctx.effects;
  auto& measured = buf.measured;
  auto& reconstructed = buf.reconstructed;
  out.reserve(buf.peak_rows.size());
  reconstructed.resize(measured.size());
  reconstructor_->reconstructMany(measured.data(), buf.guesses.data(), measured.size(), line.k,
                                  reconstructed.data());
  line.clock.lap(line.stages.ms[ScanStages::kReconstruction]);
  for (std::size_t j = 0; j < measured.size(); ++j) {
    const RowPeak& peak = buf.peaks[static_cast<std::size_t>(buf.measured_row[j])];
    auto& X = reconstructed[j];
    if (!X || !X->allFinite()) continue;
    if (line.iso_sigma != 0.0)
      *X += line.iso_sigma *
            Eigen::Vector3d(line.iso_rng.normal(), line.iso_rng.normal(), line.iso_rng.normal());
    const Eigen::Vector3d x_ref = T_line_to_ref * *X;
    const Eigen::Vector3d g_ref = true_ref_inv * peak.world;
    core::LabelledPoint& q = out.emplace_back();  // filled in place (reserved above)
    q.x = static_cast<float>(x_ref.x());
    q.y = static_cast<float>(x_ref.y());
    q.z = static_cast<float>(x_ref.z());
    q.intensity = static_cast<float>(
        effects.saturation > 0.0 ? std::min(peak.intensity, effects.saturation) : peak.intensity);
    q.label = static_cast<std::uint32_t>(peak.key >> 32);
    q.instance = static_cast<std::uint32_t>(peak.key);
    q.line = static_cast<std::uint32_t>(line.k);
    q.t = static_cast<float>(line.t - ctx.t_start);
    q.gx = static_cast<float>(g_ref.x());
    q.gy = static_cast<float>(g_ref.y());
    q.gz = static_cast<float>(g_ref.z());
  }
  line.clock.lap(line.stages.ms[ScanStages::kOutput]);
}

}  // namespace pipescan::sim
