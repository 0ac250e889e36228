// Beyond Algorithm 1: collinear pipes joined across a gap that the scan explains with a pipe
// (an occluder in front of it, or no ray at all), never across a fitting or a branch.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "PipeSteps.hpp"
#include "pipescan/core/Median.hpp"

namespace pipescan::recognition::pipes {
namespace {

// What the rays in a gap of a pipe's axis say, 1 cm slice by slice (bridgeGaps).
struct GapRays {
  std::vector<int> rays;                    // rays that would meet the pipe's surface in the slice
  std::vector<int> through;                 // ... and went on beyond it
  std::vector<int> on_line;                 // ... and stopped well before it, near the axis
  std::vector<std::vector<float>> surface;  // ... and stopped on it: distance to the surface
};

// Where the lines a + s u and b + t v (u, v unit) pass closest: (s, t, sin^2 of their angle),
// the standard closed form of the shortest segment between two lines.
struct Closest {
  float s, t, sin2;
};
Closest closestApproach(const Eigen::Vector3f& a, const Eigen::Vector3f& u,
                        const Eigen::Vector3f& b, const Eigen::Vector3f& v) {
  const float B = u.dot(v), sin2 = 1 - B * B;
  const Eigen::Vector3f w = a - b;
  const float D = u.dot(w), E = v.dot(w);
  if (!(sin2 > 0)) return {0, E, 0};
  return {(B * E - D) / sin2, (E - B * D) / sin2, sin2};
}

constexpr float kGapSlice = kSliceM;
constexpr std::size_t kGapFitPoints = 30;  // surface points in a gap worth a circle fit

// Each scan point is the end of a ray from the sensor at the origin. Where the ray passes
// closest to the axis inside the gap [g0, g1) (along the axis from `point`), well within the
// pipe's silhouette, a pipe there would have stopped it at its surface.
GapRays raysInGap(const Eigen::Vector3f& point, const Eigen::Vector3f& direction, float g0,
                  float g1, const Points& points, const PipeConfig& config) {
  const auto radius = static_cast<float>(config.radius_m);
  const auto slices = static_cast<std::size_t>(std::ceil((g1 - g0) / kGapSlice));
  GapRays out;
  out.rays.assign(slices, 0);
  out.through.assign(slices, 0);
  out.on_line.assign(slices, 0);
  out.surface.resize(slices);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    const float range = p.norm();
    if (!(range > 0)) continue;
    const Eigen::Vector3f u = p / range;
    // The closest approach of the ray s u and the axis point + t direction (both unit).
    const auto [s, t, sin2] = closestApproach(Eigen::Vector3f::Zero(), u, point, direction);
    if (sin2 < 0.09f) continue;  // a ray within 17 degrees of the axis: no clear crossing
    if (t < g0 || t >= g1 || s <= 0) continue;
    const float miss = (s * u - (point + t * direction)).norm();
    if (miss > 0.6f * radius) continue;  // grazing rays meet the surface at a slant: noisy
    const float hit = s - std::sqrt(radius * radius - miss * miss) / std::sqrt(sin2);
    const auto k = std::min(static_cast<std::size_t>((t - g0) / kGapSlice), slices - 1);
    ++out.rays[k];
    if (range > hit + config.bridge.through_m) {
      ++out.through[k];
      continue;
    }
    const Eigen::Vector3f d = p - point;
    const float off_axis = (d - direction.dot(d) * direction).norm();
    if (range < hit - config.bridge.occluder_m) {
      if (off_axis < config.bridge.clearance_m) ++out.on_line[k];
      continue;  // an occluder: it says nothing of the pipe
    }
    out.surface[k].push_back(off_axis - radius);
  }
  return out;
}

// The gap is one pipe's when no slice contradicts it and at least half the slices had rays.
bool pipeAcross(const GapRays& g, const PipeConfig& config) {
  // The two slices at each end are left out: a pipe's end as found is ragged (an occluder's
  // edge, mixed returns, a RANSAC end short of the socket), and a fitting is longer than
  // that (a socket is 3 cm deep).
  constexpr std::size_t kEnd = 2;
  if (g.rays.size() < 2 * kEnd + 1) return false;
  std::size_t seen = 0;
  for (std::size_t k = kEnd; k + kEnd < g.rays.size(); ++k) {
    if (g.rays[k] == 0) continue;  // between two scan lines, or no return at all
    ++seen;
    if (g.through[k] >= 2 || g.on_line[k] >= 2) return false;
    const auto& e = g.surface[k];
    // The slice's median surface return off the pipe's surface: a socket, a spigot or a body
    // around the axis (a leg beside the pipe leaves most of its face in view). The median,
    // not each return: the scan's noise at 4 m (2 to 3 mm) spreads them as wide as a socket.
    if (e.size() >= 3) {
      if (std::abs(core::upperMedian(e)) > config.bridge.fitting_m) return false;
    }
  }
  return seen * 2 >= g.rays.size() - 2 * kEnd;
}

// Another pipe runs into the gap from..to: its axis meets the gap's inside it and one of
// its ends is near (a tee's branch). Nearest points of the two lines as in Algorithm 2's
// Connected().
bool branchInGap(const std::vector<Pipe>& pipes, std::size_t i, std::size_t j,
                 const Eigen::Vector3f& from, const Eigen::Vector3f& direction, float span,
                 const PipeConfig& config) {
  for (std::size_t q = 0; q < pipes.size(); ++q) {
    if (q == i || q == j) continue;
    const Pipe& p = pipes[q];
    const auto [s, t, sin2] = closestApproach(from, direction, p.point, p.direction);
    if (sin2 < 0.01f) continue;  // parallel: no crossing
    if (s < 0 || s > span) continue;
    const Eigen::Vector3f on_gap = from + s * direction;
    if ((on_gap - (p.point + t * p.direction)).norm() > config.bridge.branch_axis_m) continue;
    const float end = std::min((p.ends[0] - on_gap).norm(), (p.ends[1] - on_gap).norm());
    if (end <= config.bridge.branch_end_m) return true;
  }
  return false;
}

}  // namespace

void bridgeGaps(std::vector<Pipe>& pipes, const Points& points,
                const std::vector<std::size_t>& candidates, const PipeConfig& config) {
  if (config.bridge.max_gap_m <= 0) return;
  std::vector<char> free(points.size(), 0);
  for (std::size_t i : candidates) free[i] = 1;
  for (const Pipe& p : pipes)
    for (std::size_t i : p.inliers) free[i] = 0;
  // Pairs in index order; a joined pipe takes the first one's place and may join again.
  for (bool joined = true; joined;) {
    joined = false;
    for (std::size_t i = 0; i < pipes.size() && !joined; ++i)
      for (std::size_t j = i + 1; j < pipes.size() && !joined; ++j) {
        const Pipe& a = pipes[i];
        const Pipe& b = pipes[j];
        if (!collinear(a, b, config)) continue;  // as Algorithm 1 judges it (line 6)
        // The gap along the axis of the better supported one first (no fit needed where it is
        // out of range), then along the axis fitted to both.
        const Pipe& axis = a.inliers.size() >= b.inliers.size() ? a : b;
        const Pipe& other = &axis == &a ? b : a;
        auto gapAlong = [&](const Pipe& line) {
          const float a0 = along(line, axis.ends[0]), a1 = along(line, axis.ends[1]);
          const float b0 = std::min(along(line, other.ends[0]), along(line, other.ends[1]));
          const float b1 = std::max(along(line, other.ends[0]), along(line, other.ends[1]));
          return b0 >= a1 ? std::make_pair(a1, b0) : std::make_pair(b1, a0);
        };
        {
          const auto [g0, g1] = gapAlong(axis);
          if (g1 - g0 < 2 * kGapSlice || g1 - g0 > config.bridge.max_gap_m) continue;
        }
        // One pipe through both: the pipe-sized cylinder that fits their points together. Its
        // axis is truer across the gap than either piece's carried on (a 10 cm piece's axis
        // may lean by a degree or two: 5 mm over 15 cm).
        Pipe joint = axis;
        joint.inliers.insert(joint.inliers.end(), other.inliers.begin(), other.inliers.end());
        const AxisFit fit = fitAxis(joint, points, config);
        joint.point = fit.point;
        joint.direction = fit.direction;
        // Each piece on it: a compromise axis, tilted between two pipes offset side by side,
        // fits their points together half well but neither's.
        if (offSurface(joint, a.inliers, points, config) > config.bridge.joint_fit_m ||
            offSurface(joint, b.inliers, points, config) > config.bridge.joint_fit_m)
          continue;
        const auto [g0, g1] = gapAlong(joint);
        if (g1 - g0 < 2 * kGapSlice) continue;
        const float span = g1 - g0;
        const Eigen::Vector3f direction = joint.direction;
        const Eigen::Vector3f from = joint.point + g0 * direction;
        if (branchInGap(pipes, i, j, from, direction, span, config)) continue;
        if (!pipeAcross(raysInGap(from, direction, 0.0f, span, points, config), config)) continue;
        // The free points on the surface in the gap, within the point band. Where they are
        // many, their own circle must be pipe-sized: an R-Tee's run (35 mm) stands only 3 mm
        // proud, within a slice's tolerance, when the pipes' ends reach into its sockets.
        Pipe gap;
        gap.point = from + 0.5f * span * direction;
        gap.direction = direction;
        gap.radius = static_cast<float>(config.radius_m);
        for (std::size_t k : candidates) {
          if (!free[k]) continue;
          const Eigen::Vector3f d = points[k] - from;
          const float t = direction.dot(d);
          if (t < 0 || t > span) continue;
          const float e = (d - t * direction).norm() - gap.radius;
          if (e >= -config.point_band_inner_m && e <= config.point_band_outer_m)
            gap.inliers.push_back(k);
        }
        if (gap.inliers.size() >= kGapFitPoints && config.cuts.body_min_radius_m > 0 &&
            refitRadius(gap, points) > config.cuts.body_min_radius_m)
          continue;
        Pipe joined_pipe = std::move(joint);
        joined_pipe.inliers.insert(joined_pipe.inliers.end(), gap.inliers.begin(),
                                   gap.inliers.end());
        for (std::size_t k : gap.inliers) free[k] = 0;
        std::sort(joined_pipe.inliers.begin(), joined_pipe.inliers.end());
        setExtent(joined_pipe, points);
        pipes[i] = std::move(joined_pipe);
        pipes.erase(pipes.begin() + static_cast<std::ptrdiff_t>(j));
        joined = true;
      }
  }
}

}  // namespace pipescan::recognition::pipes
