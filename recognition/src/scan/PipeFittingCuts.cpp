// Beyond Algorithm 1: a merged pipe cut where a fitting joined it to the pipes beside it, and a
// cut piece's own axis (§2.3's pipes are whole pipes between fittings).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "PipeSteps.hpp"
#include "pipescan/core/Median.hpp"

namespace pipescan::recognition::pipes {
namespace {

// The median of `values` and its standard error (1.2533 sigma / sqrt(n) for a normal sample,
// sigma from the median absolute deviation, so that a few stray points do not inflate it).
std::pair<float, float> medianAndError(std::vector<float> values) {
  const float median = core::upperMedian(values);
  for (float& v : values) v = std::abs(v - median);
  const float sigma = 1.4826f * core::upperMedian(values);
  return {median, 1.2533f * sigma / std::sqrt(static_cast<float>(values.size()))};
}

// Where the surface under a merged pipe's axis changes: between slices b - 1 and b, the
// medians of the windows on either side differ by more than fitting_jump_m and by more than
// jump_significance standard errors; of neighbouring boundaries that pass, the largest step.
std::vector<char> stepsAlong(const std::vector<std::vector<float>>& residual, float slice,
                             const PipeConfig& config) {
  const std::size_t slices = residual.size();
  std::vector<char> step_before(slices, 0);
  if (config.cuts.jump_m <= 0) return step_before;
  const auto w =
      static_cast<std::size_t>(std::max(1.0, std::round(config.cuts.jump_window_m / slice)));
  const auto enough = static_cast<std::size_t>(std::max(config.cuts.jump_min_points, 3));
  std::vector<float> step(slices, 0.0f);
  for (std::size_t b = 1; b < slices; ++b) {
    std::vector<float> left, right;
    for (std::size_t k = b > w ? b - w : 0; k < b; ++k)
      left.insert(left.end(), residual[k].begin(), residual[k].end());
    for (std::size_t k = b; k < std::min(slices, b + w); ++k)
      right.insert(right.end(), residual[k].begin(), residual[k].end());
    if (left.size() < enough || right.size() < enough) continue;
    const auto [ml, el] = medianAndError(std::move(left));
    const auto [mr, er] = medianAndError(std::move(right));
    const float d = std::abs(ml - mr);
    if (d > config.cuts.jump_m && d > config.cuts.jump_significance * std::hypot(el, er))
      step[b] = d;
  }
  for (std::size_t b = 1; b < slices; ++b) {
    if (step[b] <= 0) continue;
    bool largest = true;
    for (std::size_t k = b > w ? b - w + 1 : 1; k < std::min(slices, b + w) && largest; ++k)
      largest = k == b || step[k] < step[b] || (step[k] == step[b] && k > b);
    step_before[b] = largest;
  }
  return step_before;
}

}  // namespace

// A piece cut from a merged pipe carries the axis of the merge's best supported detection,
// which a chain of collinear detections may have pulled off this piece (2 cm at the far end of
// a metre). Where its points say so, the piece gets its own pipe-sized cylinder, if that stays
// within what Algorithm 1 calls collinear.
void refitAxis(Pipe& pipe, const Points& points, const PipeConfig& config) {
  if (config.merge.refit_offset_m <= 0 || pipe.inliers.size() < 50) return;
  const AxisFit fit =
      fitAxis(pipe, points, config, static_cast<float>(config.merge.refit_offset_m));
  if (fit.before <= config.merge.refit_offset_m || fit.shift > config.merge.offset_m ||
      fit.direction.dot(pipe.direction) < std::cos(config.merge.angle_rad))
    return;
  pipe.point = fit.point;
  pipe.direction = fit.direction;
  setExtent(pipe, points);
}

namespace {

// A merged pipe's inliers read along its axis in 1 cm slices (the axis profile): each inlier's
// slice and each slice's distances off the pipe-sized surface, with the slices' medians.
struct Profile {
  std::vector<std::vector<float>> residual;  // per slice: off the surface, m
  std::vector<std::size_t> slice_of;         // per inlier
  std::vector<float> median_of;              // per slice (0 with fewer than 3 points)
  std::size_t slices = 0;
  bool enough(std::size_t b) const { return residual[b].size() >= 3; }
};

Profile profileAlong(const Pipe& pipe, const Points& points, const PipeConfig& config) {
  Profile p;
  const float t0 = pipe.direction.dot(pipe.ends[0] - pipe.point);
  p.slices = static_cast<std::size_t>((pipe.length() / kSliceM)) + 1;
  p.residual.resize(p.slices);
  p.slice_of.resize(pipe.inliers.size());
  for (std::size_t k = 0; k < pipe.inliers.size(); ++k) {
    const AxisPoint at = onAxis(pipe, points[pipe.inliers[k]]);
    p.slice_of[k] =
        std::min(p.slices - 1, static_cast<std::size_t>(std::max(0.0f, (at.t - t0) / kSliceM)));
    p.residual[p.slice_of[k]].push_back(at.offSurface(pipe, static_cast<float>(config.radius_m)));
  }
  p.median_of.assign(p.slices, 0.0f);
  for (std::size_t b = 0; b < p.slices; ++b) {
    if (p.enough(b)) p.median_of[b] = core::upperMedian(p.residual[b]);
  }
  return p;
}

// The slices that stand proud of the pipe's own surface (the median of the slices' medians) by
// more than the sockets' half step; empty when too few slices hold points to say.
std::vector<char> proudSlices(const Profile& p, const PipeConfig& config) {
  std::vector<float> medians;
  for (std::size_t b = 0; b < p.slices; ++b)
    if (p.enough(b)) medians.push_back(p.median_of[b]);
  if (medians.size() < 3) return {};
  const float own = core::upperMedian(std::move(medians));
  std::vector<char> proud(p.slices, 0);
  for (std::size_t b = 0; b < p.slices; ++b)
    proud[b] = p.enough(b) && p.median_of[b] > own + config.cuts.step_m;
  return proud;
}

// Sockets stand proud of a pipe (38.5 against 32 mm). So does the pipe beyond a fitting when
// the merged axis, fitted on one side, misses it on the other (the scan's skew while moving, a
// support's stretch of pipe lost). A proud run at least proud_refit_min_m long whose own circle
// fit is pipe-sized is that pipe, and stays.
void keepProudPipe(std::vector<char>& proud, const Profile& p, const Pipe& pipe,
                   const Points& points, const PipeConfig& config) {
  if (config.cuts.proud_refit_min_m <= 0 || config.cuts.step_rejoin_radius_m <= 0) return;
  const auto shortest =
      static_cast<std::size_t>(std::round(config.cuts.proud_refit_min_m / kSliceM));
  for (std::size_t b = 0; b < p.slices;) {
    if (!proud[b]) {
      ++b;
      continue;
    }
    std::size_t e = b;  // [b, e]: proud slices, a thin one between two of them included
    while (e + 1 < p.slices &&
           (proud[e + 1] || (!p.enough(e + 1) && e + 2 < p.slices && proud[e + 2])))
      ++e;
    if (e - b + 1 >= shortest) {
      Pipe run = pipe;
      run.inliers.clear();
      for (std::size_t k = 0; k < pipe.inliers.size(); ++k)
        if (p.slice_of[k] >= b && p.slice_of[k] <= e) run.inliers.push_back(pipe.inliers[k]);
      if (refitRadius(run, points) <= config.cuts.step_rejoin_radius_m)
        std::fill(proud.begin() + b, proud.begin() + e + 1, 0);
    }
    b = e + 1;
  }
}

// A step with a long piece of pipe on both sides is no fitting (a fitting's body that fits a
// pipe-sized cylinder is at most 8 cm long, the R-Tee's): the scan's own skew, made while
// moving, or the axis leaning through a long pipe.
void dropStepsBetweenLongSides(std::vector<char>& step_before, const std::vector<char>& proud,
                               const PipeConfig& config) {
  const std::size_t slices = proud.size();
  const auto long_side =
      static_cast<std::size_t>(std::round(config.cuts.step_long_side_m / kSliceM));
  std::size_t last_cut = 0;
  for (std::size_t b = 1; b < slices; ++b) {
    if (proud[b]) last_cut = b + 1;
    if (!step_before[b]) continue;
    std::size_t next = b + 1;
    while (next < slices && !proud[next] && !step_before[next]) ++next;
    if (long_side > 0 && b - last_cut >= long_side && next - b >= long_side)
      step_before[b] = 0;
    else
      last_cut = b;
  }
}

// The pieces between proud slices and steps, each with its inliers, and whether it begins at a
// step (else after proud slices).
std::vector<Pipe> piecesBetweenCuts(const Pipe& pipe, const Profile& p,
                                    const std::vector<char>& proud,
                                    const std::vector<char>& step_before,
                                    std::vector<char>& after_step) {
  std::vector<int> piece_of(p.slices, -1);
  int pieces = 0;
  bool open = false;
  for (std::size_t b = 0; b < p.slices; ++b) {
    if (proud[b]) {
      open = false;
      continue;
    }
    if (!open || step_before[b]) {
      after_step.push_back(open);
      ++pieces;
      open = true;
    }
    piece_of[b] = pieces - 1;
  }
  std::vector<Pipe> out(static_cast<std::size_t>(pieces), pipe);
  for (Pipe& q : out) q.inliers.clear();
  for (std::size_t k = 0; k < pipe.inliers.size(); ++k)
    if (piece_of[p.slice_of[k]] >= 0)
      out[piece_of[p.slice_of[k]]].inliers.push_back(pipe.inliers[k]);
  return out;
}

// A step is a fitting's body beside a pipe only when one side is wider than a pipe: two
// pipe-sized pieces either side are one pipe whose surface wanders under the axis (the scan's
// noise and skew at 4 m give 2 to 4 mm over 10 cm). Pipe-sized pieces closer than any
// fitting's length (the shortest, the R-Tee's run, holds its pipes' ends 8 cm apart) are one
// pipe that a support's leg, proud of it, cut; both long enough and with points enough to be
// pipes on their own (a fitting's socket fits a pipe's radius too).
std::vector<Pipe> rejoinPipeSized(std::vector<Pipe> out, const std::vector<char>& after_step,
                                  const Pipe& pipe, const Points& points,
                                  const PipeConfig& config) {
  std::vector<Pipe> kept;
  bool last_pipe_sized = false;
  const float min_length = static_cast<float>(config.min_length_m);
  const auto min_points = static_cast<std::size_t>(config.min_points);
  for (std::size_t p = 0; p < out.size(); ++p) {
    if (out[p].inliers.empty()) continue;
    const bool pipe_sized = config.cuts.step_rejoin_radius_m > 0 &&
                            refitRadius(out[p], points) <= config.cuts.step_rejoin_radius_m;
    setExtent(out[p], points);
    const bool near = !kept.empty() && config.cuts.piece_join_gap_m > 0 &&
                      out[p].length() >= min_length && kept.back().length() >= min_length &&
                      out[p].inliers.size() >= min_points &&
                      kept.back().inliers.size() >= min_points &&
                      pipe.direction.dot(out[p].ends[0] - kept.back().ends[1]) <
                          static_cast<float>(config.cuts.piece_join_gap_m);
    if ((after_step[p] || near) && pipe_sized && last_pipe_sized && !kept.empty()) {
      Pipe& last = kept.back();
      last.inliers.insert(last.inliers.end(), out[p].inliers.begin(), out[p].inliers.end());
      last.point = pipe.point;
      setExtent(last, points);
      continue;
    }
    last_pipe_sized = pipe_sized;
    kept.push_back(std::move(out[p]));
  }
  return kept;
}

}  // namespace

// A fitting's socket or body seen from one side fits a 32 mm cylinder with a shifted axis, and
// Algorithm 1 then joins it to the pipes on either side: one "pipe" through a valve. Against
// the merged pipe's axis its points stand proud (sockets 6.5 mm): the pipe is cut where
// 1 cm slices along the axis stand proud of the pipe's own surface, and those points leave it.
// The same compromise axis through a fitting's body (the R-Tee's, 35 mm) and a pipe shows as a
// step in the distance from the axis where one ends and the other begins: cut there too.
std::vector<Pipe> splitAtFittings(const Pipe& pipe, const Points& points,
                                  const PipeConfig& config) {
  const Profile profile = profileAlong(pipe, points, config);
  std::vector<char> proud = proudSlices(profile, config);
  if (proud.empty()) return {pipe};
  keepProudPipe(proud, profile, pipe, points, config);
  std::vector<char> step_before = stepsAlong(profile.residual, kSliceM, config);
  dropStepsBetweenLongSides(step_before, proud, config);
  std::vector<char> after_step;
  std::vector<Pipe> pieces = piecesBetweenCuts(pipe, profile, proud, step_before, after_step);
  return rejoinPipeSized(std::move(pieces), after_step, pipe, points, config);
}

}  // namespace pipescan::recognition::pipes
