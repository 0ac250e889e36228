// Beyond Algorithm 1: the points a pipe owns away from its ends (a wider band: no socket there)
// and beyond them, walked slice by slice up to a fitting's socket.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "PipeSteps.hpp"
#include "pipescan/core/Median.hpp"
#include "pipescan/core/Parallel.hpp"

namespace pipescan::recognition::pipes {

void absorbInterior(std::vector<Pipe>& pipes, const Points& points,
                    const std::vector<std::size_t>& candidates, const PipeConfig& config) {
  if (config.ends.interior_band_outer_m <= config.point_band_outer_m) return;
  const float radius = static_cast<float>(config.radius_m);
  const auto inner = static_cast<float>(config.ends.interior_band_inner_m);
  const auto outer = static_cast<float>(config.ends.interior_band_outer_m);
  const auto margin = static_cast<float>(config.ends.interior_margin_m);
  std::vector<char> held(points.size(), 0);
  for (const Pipe& p : pipes)
    for (std::size_t i : p.inliers) held[i] = 1;
  // Each pipe's band is found side by side against the points no pipe held before; the
  // points are then handed out pipe after pipe, so a point in two bands goes to the first
  // pipe, as a plain loop over the pipes would give it.
  std::vector<std::vector<std::size_t>> band(pipes.size());
  core::parallelFor(pipes.size(), [&](std::size_t k) {
    const Pipe& pipe = pipes[k];
    const float t0 = pipe.direction.dot(pipe.ends[0] - pipe.point) + margin;
    const float t1 = pipe.direction.dot(pipe.ends[1] - pipe.point) - margin;
    if (t1 <= t0) return;
    for (std::size_t i : candidates) {
      if (held[i]) continue;
      const AxisPoint at = onAxis(pipe, points[i]);
      if (at.t < t0 || at.t > t1) continue;
      const float e = at.offSurface(pipe, radius);
      if (e < -inner || e > outer) continue;
      band[k].push_back(i);
    }
  });
  for (std::size_t k = 0; k < pipes.size(); ++k) {
    bool grew = false;
    for (std::size_t i : band[k]) {
      if (held[i]) continue;
      pipes[k].inliers.push_back(i);
      held[i] = 1;
      grew = true;
    }
    if (grew) std::sort(pipes[k].inliers.begin(), pipes[k].inliers.end());
  }
}

void extendToFittings(std::vector<Pipe>& pipes, const Points& points,
                      const std::vector<std::size_t>& candidates, const PipeConfig& config) {
  if (config.ends.max_extension_m <= 0) return;
  const float radius = static_cast<float>(config.radius_m);
  const auto inner = static_cast<float>(config.point_band_inner_m);
  const auto outer = static_cast<float>(config.point_band_outer_m);
  const auto slices = static_cast<int>(std::lround(config.ends.max_extension_m / kSliceM));
  // Points no pipe holds yet.
  std::vector<char> held(points.size(), 0);
  for (const Pipe& p : pipes)
    for (std::size_t i : p.inliers) held[i] = 1;
  for (Pipe& pipe : pipes) {
    // Per end, the free points along the axis beyond it, up to the judging radius (the
    // sockets' 38.5 mm and a little), by slice.
    std::array<std::vector<std::vector<std::pair<std::size_t, float>>>, 2> by_slice;
    for (auto& b : by_slice) b.resize(static_cast<std::size_t>(slices));
    const float t0 = pipe.direction.dot(pipe.ends[0] - pipe.point);
    const float t1 = pipe.direction.dot(pipe.ends[1] - pipe.point);
    for (std::size_t i : candidates) {
      if (held[i]) continue;
      const AxisPoint at = onAxis(pipe, points[i]);
      const float t = at.t;
      const int end = t < t0 ? 0 : t > t1 ? 1 : -1;
      if (end < 0) continue;
      const float beyond = end == 0 ? t0 - t : t - t1;
      const int b = static_cast<int>(beyond / kSliceM);
      if (b >= slices) continue;
      const float e = at.offSurface(pipe, radius);
      if (e < -2 * inner || e > 4 * outer) continue;
      by_slice[end][static_cast<std::size_t>(b)].emplace_back(i, e);
    }
    bool grew = false;
    for (int end = 0; end < 2; ++end) {
      int empty = 0;
      for (int b = 0; b < slices; ++b) {
        auto& here = by_slice[end][static_cast<std::size_t>(b)];
        if (here.size() < 3) {
          if (++empty >= 2) break;  // a gap: the pipe ends, or the view of it does
          continue;
        }
        empty = 0;
        std::vector<float> e;
        for (const auto& [i, r] : here) e.push_back(r);
        if (core::upperMedian(std::move(e)) > config.ends.extension_stop_m)
          break;  // the socket: the object starts
        for (const auto& [i, r] : here)
          if (r >= -inner && r <= outer) {
            pipe.inliers.push_back(i);
            held[i] = 1;
            grew = true;
          }
      }
    }
    if (grew) {
      std::sort(pipe.inliers.begin(), pipe.inliers.end());
      setExtent(pipe, points);
    }
  }
}

}  // namespace pipescan::recognition::pipes
