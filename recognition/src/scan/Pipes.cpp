#include "pipescan/recognition/scan/Pipes.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/sample_consensus/sac_model_circle.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>
#include <utility>

#include "../PclCloud.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/core/Parallel.hpp"

namespace pipescan::recognition {
namespace {

using pclcloud::Cloud;
using pclcloud::Normals;

struct Axis {
  Eigen::Vector3f point;
  Eigen::Vector3f direction;  // unit
  float radius;
};

// One run of a RANSAC cylinder's inliers: its axis and extent along it.
struct Run {
  Axis axis;
  float t0, t1;
};

// The voxel copy with normals, NaN normals dropped (they would poison RANSAC's normal test).
void voxelCopy(const Points& points, const std::vector<std::size_t>& candidates,
               const PipeConfig& config, Cloud::Ptr& cloud, Normals::Ptr& normals) {
  Points chosen;
  chosen.reserve(candidates.size());
  for (std::size_t i : candidates) chosen.push_back(points[i]);
  const auto voxels = pclcloud::voxelGrid(pclcloud::toPcl(chosen), config.voxel_m);
  const Normals estimated = pclcloud::normalsOf(voxels, config.normal_radius_m);
  cloud = std::make_shared<Cloud>();
  normals = std::make_shared<Normals>();
  for (std::size_t i = 0; i < voxels->size(); ++i) {
    if (!pclcloud::finiteNormal(estimated[i])) continue;
    cloud->push_back((*voxels)[i]);
    normals->push_back(estimated[i]);
  }
}

// Algorithm 1, line 4 (DetectPipes): RANSAC rounds on the voxel copy; each round's inliers are
// split into connected runs along the axis (gaps longer than run_gap_m separate two pipes on
// one line, e.g. both sides of a valve).
void ransacRunsIn(Cloud::Ptr cloud, Normals::Ptr normals, const PipeConfig& config,
                  std::vector<Run>& runs) {
  pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> sac;
  sac.setModelType(pcl::SACMODEL_CYLINDER);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setNormalDistanceWeight(config.normal_weight);
  sac.setDistanceThreshold(config.distance_threshold_m);
  sac.setMaxIterations(config.max_iterations);
  sac.setRadiusLimits(config.radius_m - config.radius_tolerance_m,
                      config.radius_m + config.radius_tolerance_m);
  sac.setOptimizeCoefficients(true);
  const std::size_t min_inliers = static_cast<std::size_t>(std::max(config.chunk_min_inliers, 3));
  for (int round = 0; round < config.max_pipes && cloud->size() >= min_inliers; ++round) {
    // A cylinder's second sample drawn near its first: two points of one pipe, not of two
    // surfaces across the scan (most random pairs would give radii outside the limits).
    // Unsorted: the second sample is drawn at random among the neighbours, so their order by
    // distance is not needed, and sorting them was a third of RANSAC's time.
    auto tree = std::make_shared<pclcloud::SerialKdTree>(false);
    tree->setInputCloud(cloud);
    sac.setSamplesMaxDist(config.sample_distance_m, tree);
    sac.setInputCloud(cloud);
    sac.setInputNormals(normals);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients model;
    sac.segment(inliers, model);
    if (model.values.size() != 7 || inliers.indices.size() < min_inliers) break;
    Axis axis{{model.values[0], model.values[1], model.values[2]},
              {model.values[3], model.values[4], model.values[5]},
              std::abs(model.values[6])};  // the refined radius may come out negative
    const float norm = axis.direction.norm();
    const bool usable = axis.point.allFinite() && axis.direction.allFinite() && norm > 0 &&
                        std::abs(axis.radius - config.radius_m) <= config.fit_tolerance_m;
    if (usable) {
      axis.direction /= norm;
      std::vector<float> t;
      t.reserve(inliers.indices.size());
      for (int i : inliers.indices)
        t.push_back(axis.direction.dot((*cloud)[i].getVector3fMap() - axis.point));
      std::sort(t.begin(), t.end());
      std::size_t begin = 0;
      for (std::size_t k = 1; k <= t.size(); ++k) {
        if (k < t.size() && t[k] - t[k - 1] <= config.run_gap_m) continue;
        const std::size_t count = k - begin;
        // A run cut by the chunk's edge is short: lengths are judged after merging.
        if (count * 2 >= min_inliers) runs.push_back({axis, t[begin], t[k - 1]});
        begin = k;
      }
    }
    // The round's inliers leave the copy whether or not they made a pipe, so that the next
    // round looks elsewhere.
    pclcloud::removeIndices(cloud, normals, inliers.indices);
  }
}

// Algorithm 1, line 4 over the whole copy: RANSAC chunk by chunk (cubes of chunk_m). In a
// chunk a pipe holds a large share of the points, so RANSAC's adaptive count ends after tens
// of iterations instead of running to its limit over the whole scan, and a short pipe is not
// outvoted by long ones. A pipe crossing chunks gives one run per chunk, which Algorithm 1
// merges. The copy is cut by chunk_passes grids, grid k shifted by k / chunk_passes of a
// chunk along each axis: a short pipe cut by one grid's chunk faces, or whose points a
// fitting's failed round took away (a round's inliers leave its chunk either way), lies
// whole in a chunk of another, and Algorithm 1 merges what two grids both find.
std::vector<Run> ransacRuns(const Cloud::Ptr& cloud, const Normals::Ptr& normals,
                            const PipeConfig& config) {
  std::vector<Run> runs;
  if (cloud->empty()) return runs;
  Eigen::Vector3f lo = (*cloud)[0].getVector3fMap();
  for (const auto& p : *cloud) lo = lo.cwiseMin(p.getVector3fMap());
  const auto size = static_cast<float>(config.chunk_m);
  const int passes = std::max(config.chunk_passes, 1);
  std::map<std::array<int, 4>, std::vector<std::size_t>> chunks;  // ordered: same bytes
  for (int k = 0; k < passes; ++k) {
    const float shift = size * static_cast<float>(k) / static_cast<float>(passes);
    const Eigen::Vector3f origin = lo - Eigen::Vector3f::Constant(shift);
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      const Eigen::Vector3f c = ((*cloud)[i].getVector3fMap() - origin) / size;  // >= 0
      chunks[{k, static_cast<int>(c.x()), static_cast<int>(c.y()), static_cast<int>(c.z())}]
          .push_back(i);
    }
  }
  // The chunks are independent (PCL's RANSAC draws from a fixed seed per call), so they run
  // side by side and their runs are joined in the chunks' order: the same runs on any threads.
  std::vector<const std::vector<std::size_t>*> busy;
  for (const auto& [key, members] : chunks)
    if (members.size() >= static_cast<std::size_t>(config.chunk_min_inliers))
      busy.push_back(&members);
  std::vector<std::vector<Run>> per_chunk(busy.size());
  core::parallelFor(busy.size(), [&](std::size_t c) {
    auto part = std::make_shared<Cloud>();
    auto part_normals = std::make_shared<Normals>();
    for (std::size_t i : *busy[c]) {
      part->push_back((*cloud)[i]);
      part_normals->push_back((*normals)[i]);
    }
    ransacRunsIn(part, part_normals, config, per_chunk[c]);
  });
  for (auto& r : per_chunk) runs.insert(runs.end(), r.begin(), r.end());
  return runs;
}

// The pipe's extremities: its inliers projected on the axis, minimum and maximum (§2.3).
void setExtent(Pipe& pipe, const Points& points) {
  float t0 = std::numeric_limits<float>::infinity(), t1 = -t0;
  for (std::size_t i : pipe.inliers) {
    const float t = pipe.direction.dot(points[i] - pipe.point);
    t0 = std::min(t0, t);
    t1 = std::max(t1, t);
  }
  const Eigen::Vector3f origin = pipe.point;
  pipe.ends = {origin + t0 * pipe.direction, origin + t1 * pipe.direction};
  pipe.point = origin + 0.5f * (t0 + t1) * pipe.direction;
}

// The radius of the circle fitted to the piece's own points across its axis (PCL's
// Levenberg-Marquardt circle refinement, from the axis as found), m: the merged pipe's axis
// may lean towards the pipe beside a fitting, which keeps its direction but not its centre.
float refitRadius(const Pipe& pipe, const Points& points) {
  const Eigen::Vector3f d = pipe.direction;
  const Eigen::Vector3f u = d.unitOrthogonal(), v = d.cross(u);
  auto across = std::make_shared<pclcloud::Cloud>();
  across->reserve(pipe.inliers.size());
  for (std::size_t i : pipe.inliers) {
    const Eigen::Vector3f q = points[i] - pipe.point;
    across->emplace_back(u.dot(q), v.dot(q), 0.0f);
  }
  pcl::SampleConsensusModelCircle2D<pcl::PointXYZ> model(across);
  Eigen::VectorXf start(3), fitted;
  start << 0.0f, 0.0f, pipe.radius;
  pcl::Indices all(across->size());
  std::iota(all.begin(), all.end(), 0);
  model.optimizeModelCoefficients(all, start, fitted);
  return fitted.size() == 3 && fitted.allFinite() ? std::abs(fitted[2]) : pipe.radius;
}

// The residuals of a pipe-sized cylinder to a piece's points (distance to the axis minus the
// known radius), for Eigen's Levenberg-Marquardt. Parameters: the axis point's offset (a, b) across
// the start axis at its middle and the direction's tilt (alpha, beta) towards the same two
// directions.
struct AxisResiduals {
  using Scalar = float;
  using InputType = Eigen::VectorXf;
  using ValueType = Eigen::VectorXf;
  using JacobianType = Eigen::MatrixXf;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  const std::vector<Eigen::Vector3f>& q;  // the points, relative to the start axis' middle
  Eigen::Vector3f u, v, w;                // across, across, along the start axis
  float radius;
  int inputs() const { return 4; }
  int values() const { return static_cast<int>(q.size()); }
  Eigen::Vector3f point(const Eigen::VectorXf& x) const { return x[0] * u + x[1] * v; }
  Eigen::Vector3f direction(const Eigen::VectorXf& x) const {
    return (w + x[2] * u + x[3] * v).normalized();
  }
  int operator()(const Eigen::VectorXf& x, Eigen::VectorXf& f) const {
    const Eigen::Vector3f p = point(x), d = direction(x);
    for (std::size_t i = 0; i < q.size(); ++i) {
      const Eigen::Vector3f r = q[i] - p;
      f[static_cast<Eigen::Index>(i)] = (r - d.dot(r) * d).norm() - radius;
    }
    return 0;
  }
};

float medianAbs(std::vector<float> e) {
  for (float& x : e) x = std::abs(x);
  std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2), e.end());
  return e[e.size() / 2];
}

// Median distance of points[indices] from the pipe-sized cylinder about `line`'s axis, m.
float offSurface(const Pipe& line, const std::vector<std::size_t>& indices, const Points& points,
                 const PipeConfig& config) {
  std::vector<float> e;
  e.reserve(indices.size());
  for (std::size_t i : indices)
    e.push_back(axisDistance(line, points[i]) - static_cast<float>(config.radius_m));
  return e.empty() ? 0.0f : medianAbs(std::move(e));
}

// The pipe-sized cylinder (the known radius, §2.3) that fits a pipe's inliers best, from its
// axis: Eigen's Levenberg-Marquardt on the points' distances to the axis.
struct AxisFit {
  Eigen::Vector3f point, direction;
  float before = 0, after = 0;  // median |distance to the axis - radius|, m, before and after
  float shift = 0;              // how far the axis moved at the pipe's middle, m
};
// No fit when the axis already fits within `good_enough`, m.
AxisFit fitAxis(const Pipe& pipe, const Points& points, const PipeConfig& config,
                float good_enough = 0) {
  std::vector<Eigen::Vector3f> q;
  q.reserve(pipe.inliers.size());
  for (std::size_t i : pipe.inliers) q.push_back(points[i] - pipe.point);
  const Eigen::Vector3f w = pipe.direction, u = w.unitOrthogonal(), v = w.cross(u);
  AxisResiduals residuals{q, u, v, w, static_cast<float>(config.radius_m)};
  Eigen::VectorXf x = Eigen::VectorXf::Zero(4), f(residuals.values());
  AxisFit out{pipe.point, pipe.direction};
  residuals(x, f);
  out.before = out.after = medianAbs({f.data(), f.data() + f.size()});
  if (out.before <= good_enough) return out;
  Eigen::NumericalDiff<AxisResiduals> diff(residuals);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<AxisResiduals>, float> lm(diff);
  lm.minimize(x);
  if (!x.allFinite()) return out;
  residuals(x, f);
  const float after = medianAbs({f.data(), f.data() + f.size()});
  if (!(after < out.before)) return out;
  out.after = after;
  out.point = pipe.point + residuals.point(x);
  out.direction = residuals.direction(x);
  out.shift = residuals.point(x).norm();
  return out;
}

// A short piece whose own fit is wider than a pipe: a fitting's body or run (the R-Tee's,
// 35 mm under 38.5 mm sockets, 17 cm at most) that a pipe-sized cylinder took in.
bool fittingPiece(const Pipe& pipe, const Points& points, const PipeConfig& config) {
  if (config.body_min_radius_m <= 0 || pipe.length() >= config.body_max_length_m) return false;
  return refitRadius(pipe, points) > config.body_min_radius_m;
}

float along(const Pipe& pipe, const Eigen::Vector3f& p) {
  return pipe.direction.dot(p - pipe.point);
}

// Algorithm 1, line 6: Colinear(Pj, Pk).
bool collinear(const Pipe& a, const Pipe& b, const PipeConfig& config) {
  return std::abs(a.direction.dot(b.direction)) >= std::cos(config.merge_angle_rad) &&
         axisDistance(a, b.point) <= config.merge_offset_m &&
         axisDistance(b, a.point) <= config.merge_offset_m;
}

// Algorithm 1, line 6: Colinear(Pj, Pk) and Overlapped(Pj, Pk).
bool duplicates(const Pipe& a, const Pipe& b, const PipeConfig& config) {
  if (!collinear(a, b, config)) return false;
  const float a0 = along(a, a.ends[0]), a1 = along(a, a.ends[1]);
  const float b0 = std::min(along(a, b.ends[0]), along(a, b.ends[1]));
  const float b1 = std::max(along(a, b.ends[0]), along(a, b.ends[1]));
  const float gap = std::max(b0 - a1, a0 - b1);  // negative when they overlap
  return gap < config.merge_overlap_m;
}

// The median of `values` and its standard error (1.2533 sigma / sqrt(n) for a normal sample,
// sigma from the median absolute deviation, so that a few stray points do not inflate it).
std::pair<float, float> medianAndError(std::vector<float> values) {
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const float median = values[mid];
  for (float& v : values) v = std::abs(v - median);
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const float sigma = 1.4826f * values[mid];
  return {median, 1.2533f * sigma / std::sqrt(static_cast<float>(values.size()))};
}

// Where the surface under a merged pipe's axis changes: between slices b - 1 and b, the
// medians of the windows on either side differ by more than fitting_jump_m and by more than
// jump_significance standard errors; of neighbouring boundaries that pass, the largest step.
std::vector<char> stepsAlong(const std::vector<std::vector<float>>& residual, float slice,
                             const PipeConfig& config) {
  const std::size_t slices = residual.size();
  std::vector<char> step_before(slices, 0);
  if (config.fitting_jump_m <= 0) return step_before;
  const auto w = static_cast<std::size_t>(std::max(1.0, std::round(config.jump_window_m / slice)));
  const auto enough = static_cast<std::size_t>(std::max(config.jump_min_points, 3));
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
    if (d > config.fitting_jump_m && d > config.jump_significance * std::hypot(el, er)) step[b] = d;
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
  if (config.refit_offset_m <= 0 || pipe.inliers.size() < 50) return;
  const AxisFit fit = fitAxis(pipe, points, config, static_cast<float>(config.refit_offset_m));
  if (fit.before <= config.refit_offset_m || fit.shift > config.merge_offset_m ||
      fit.direction.dot(pipe.direction) < std::cos(config.merge_angle_rad))
    return;
  pipe.point = fit.point;
  pipe.direction = fit.direction;
  setExtent(pipe, points);
}

// A fitting's socket or body seen from one side fits a 32 mm cylinder with a shifted axis, and
// Algorithm 1 then joins it to the pipes on either side: one "pipe" through a valve. Against
// the merged pipe's axis its points stand proud (sockets 6.5 mm): the pipe is cut where
// 1 cm slices along the axis stand proud of the pipe's own surface, and those points leave it.
// The same compromise axis through a fitting's body (the R-Tee's, 35 mm) and a pipe shows as a
// step in the distance from the axis where one ends and the other begins: cut there too.
std::vector<Pipe> splitAtFittings(const Pipe& pipe, const Points& points,
                                  const PipeConfig& config) {
  const float slice = 0.01f;
  const float t0 = pipe.direction.dot(pipe.ends[0] - pipe.point);
  const auto slices = static_cast<std::size_t>((pipe.length() / slice)) + 1;
  std::vector<std::vector<float>> residual(slices);
  std::vector<std::size_t> slice_of(pipe.inliers.size());
  for (std::size_t k = 0; k < pipe.inliers.size(); ++k) {
    const Eigen::Vector3f d = points[pipe.inliers[k]] - pipe.point;
    const float t = pipe.direction.dot(d);
    slice_of[k] = std::min(slices - 1, static_cast<std::size_t>(std::max(0.0f, (t - t0) / slice)));
    residual[slice_of[k]].push_back((d - t * pipe.direction).norm() -
                                    static_cast<float>(config.radius_m));
  }
  std::vector<float> medians;
  std::vector<float> median_of(slices, 0.0f);
  for (std::size_t b = 0; b < slices; ++b) {
    auto& r = residual[b];
    if (r.size() < 3) continue;
    std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
    median_of[b] = r[r.size() / 2];
    medians.push_back(median_of[b]);
  }
  if (medians.size() < 3) return {pipe};
  std::nth_element(medians.begin(), medians.begin() + medians.size() / 2, medians.end());
  const float own = medians[medians.size() / 2];
  std::vector<char> proud(slices, 0);
  for (std::size_t b = 0; b < slices; ++b)
    proud[b] = residual[b].size() >= 3 && median_of[b] > own + config.fitting_step_m;
  // Sockets stand proud of a pipe (38.5 against 32 mm). So does the pipe beyond a fitting
  // when the merged axis, fitted on one side, misses it on the other (the scan's skew: 3 to
  // 6 mm over a metre, and a support's 30 cm of pipe lost). A proud run at least
  // proud_refit_min_m long whose own circle fit is pipe-sized is that pipe, and stays.
  if (config.proud_refit_min_m > 0 && config.step_rejoin_radius_m > 0) {
    const auto shortest = static_cast<std::size_t>(std::round(config.proud_refit_min_m / slice));
    for (std::size_t b = 0; b < slices;) {
      if (!proud[b]) {
        ++b;
        continue;
      }
      std::size_t e = b;  // [b, e]: proud slices, a thin one between two of them included
      while (e + 1 < slices &&
             (proud[e + 1] || (residual[e + 1].size() < 3 && e + 2 < slices && proud[e + 2])))
        ++e;
      if (e - b + 1 >= shortest) {
        Pipe run = pipe;
        run.inliers.clear();
        for (std::size_t k = 0; k < pipe.inliers.size(); ++k)
          if (slice_of[k] >= b && slice_of[k] <= e) run.inliers.push_back(pipe.inliers[k]);
        if (refitRadius(run, points) <= config.step_rejoin_radius_m)
          std::fill(proud.begin() + b, proud.begin() + e + 1, 0);
      }
      b = e + 1;
    }
  }
  std::vector<char> step_before = stepsAlong(residual, slice, config);
  // A step with a long piece of pipe on both sides is no fitting (a fitting's body that fits
  // a pipe-sized cylinder is at most 8 cm long, the R-Tee's): the scan's own skew, made while
  // moving, or the axis leaning through a long pipe.
  const auto long_side = static_cast<std::size_t>(std::round(config.step_long_side_m / slice));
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
  // Pieces between proud slices and steps.
  std::vector<int> piece_of(slices, -1);
  std::vector<char> after_step;  // per piece: it begins at a step (else after proud slices)
  int pieces = 0;
  bool open = false;
  for (std::size_t b = 0; b < slices; ++b) {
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
  for (Pipe& p : out) p.inliers.clear();
  for (std::size_t k = 0; k < pipe.inliers.size(); ++k)
    if (piece_of[slice_of[k]] >= 0) out[piece_of[slice_of[k]]].inliers.push_back(pipe.inliers[k]);
  // A step is a fitting's body beside a pipe only when one side is wider than a pipe: two
  // pipe-sized pieces either side are one pipe whose surface wanders under the axis (the scan's
  // noise and skew at 4 m give 2 to 4 mm over 10 cm, and cut a 40 cm pipe into 5 cm pieces).
  std::vector<Pipe> kept;
  bool last_pipe_sized = false;
  for (std::size_t p = 0; p < out.size(); ++p) {
    if (out[p].inliers.empty()) continue;
    const bool pipe_sized = config.step_rejoin_radius_m > 0 &&
                            refitRadius(out[p], points) <= config.step_rejoin_radius_m;
    setExtent(out[p], points);
    // Pipe-sized pieces closer than any fitting's length (the shortest, the R-Tee's run, holds
    // its pipes' ends 8 cm apart) are one pipe that a support's leg, proud of it, cut; both
    // long enough and with points enough to be pipes on their own (a fitting's socket fits a
    // pipe's radius too).
    const float min_length = static_cast<float>(config.min_length_m);
    const auto min_points = static_cast<std::size_t>(config.min_points);
    const bool near = !kept.empty() && config.piece_join_gap_m > 0 &&
                      out[p].length() >= min_length && kept.back().length() >= min_length &&
                      out[p].inliers.size() >= min_points &&
                      kept.back().inliers.size() >= min_points &&
                      pipe.direction.dot(out[p].ends[0] - kept.back().ends[1]) <
                          static_cast<float>(config.piece_join_gap_m);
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

void absorbInterior(std::vector<Pipe>& pipes, const Points& points,
                    const std::vector<std::size_t>& candidates, const PipeConfig& config) {
  if (config.interior_band_outer_m <= config.point_band_outer_m) return;
  const float radius = static_cast<float>(config.radius_m);
  const auto inner = static_cast<float>(config.interior_band_inner_m);
  const auto outer = static_cast<float>(config.interior_band_outer_m);
  const auto margin = static_cast<float>(config.interior_margin_m);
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
      const Eigen::Vector3f d = points[i] - pipe.point;
      const float t = pipe.direction.dot(d);
      if (t < t0 || t > t1) continue;
      const float e = (d - t * pipe.direction).norm() - radius;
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
  if (config.max_extension_m <= 0) return;
  const float slice = 0.01f, radius = static_cast<float>(config.radius_m);
  const auto inner = static_cast<float>(config.point_band_inner_m);
  const auto outer = static_cast<float>(config.point_band_outer_m);
  const auto slices = static_cast<int>(std::lround(config.max_extension_m / slice));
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
      const Eigen::Vector3f d = points[i] - pipe.point;
      const float t = pipe.direction.dot(d);
      const int end = t < t0 ? 0 : t > t1 ? 1 : -1;
      if (end < 0) continue;
      const float beyond = end == 0 ? t0 - t : t - t1;
      const int b = static_cast<int>(beyond / slice);
      if (b >= slices) continue;
      const float e = (d - t * pipe.direction).norm() - radius;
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
        std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
        if (e[e.size() / 2] > config.extension_stop_m) break;  // the socket: the object starts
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

constexpr float kGapSlice = 0.01f;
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
    if (range > hit + config.bridge_through_m) {
      ++out.through[k];
      continue;
    }
    const Eigen::Vector3f d = p - point;
    const float off_axis = (d - direction.dot(d) * direction).norm();
    if (range < hit - config.bridge_occluder_m) {
      if (off_axis < config.bridge_clearance_m) ++out.on_line[k];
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
      auto m = e;
      std::nth_element(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(m.size() / 2), m.end());
      if (std::abs(m[m.size() / 2]) > config.bridge_fitting_m) return false;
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
    if ((on_gap - (p.point + t * p.direction)).norm() > config.bridge_branch_axis_m) continue;
    const float end = std::min((p.ends[0] - on_gap).norm(), (p.ends[1] - on_gap).norm());
    if (end <= config.bridge_branch_end_m) return true;
  }
  return false;
}

}  // namespace

void bridgeGaps(std::vector<Pipe>& pipes, const Points& points,
                const std::vector<std::size_t>& candidates, const PipeConfig& config) {
  if (config.bridge_max_gap_m <= 0) return;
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
          if (g1 - g0 < 2 * kGapSlice || g1 - g0 > config.bridge_max_gap_m) continue;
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
        if (offSurface(joint, a.inliers, points, config) > config.bridge_joint_fit_m ||
            offSurface(joint, b.inliers, points, config) > config.bridge_joint_fit_m)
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
        if (gap.inliers.size() >= kGapFitPoints && config.body_min_radius_m > 0 &&
            refitRadius(gap, points) > config.body_min_radius_m)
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

float axisDistance(const Pipe& pipe, const Eigen::Vector3f& p) {
  const Eigen::Vector3f d = p - pipe.point;
  return (d - pipe.direction.dot(d) * pipe.direction).norm();
}

std::vector<Pipe> mergePipes(std::vector<Pipe> detections, const Points& points,
                             const PipeConfig& config) {
  std::vector<Pipe> out;
  std::vector<char> used(detections.size(), 0);
  for (std::size_t i = 0; i < detections.size(); ++i) {  // line 5
    if (used[i]) continue;
    // Line 6: the duplicates of P_i, grown until no further detection is collinear and
    // overlapping with one of them.
    std::vector<std::size_t> group = {i};
    used[i] = 1;
    for (std::size_t g = 0; g < group.size(); ++g)
      for (std::size_t j = 0; j < detections.size(); ++j)
        if (!used[j] && duplicates(detections[group[g]], detections[j], config)) {
          used[j] = 1;
          group.push_back(j);
        }
    // Line 7 (MergePipes): the axis of the best supported detection, the union of the inliers,
    // the extent of the union along that axis.
    const std::size_t best = *std::max_element(group.begin(), group.end(), [&](auto a, auto b) {
      return detections[a].inliers.size() < detections[b].inliers.size();
    });
    Pipe merged = detections[best];
    for (std::size_t g : group)
      if (g != best)
        merged.inliers.insert(merged.inliers.end(), detections[g].inliers.begin(),
                              detections[g].inliers.end());
    std::sort(merged.inliers.begin(), merged.inliers.end());
    merged.inliers.erase(std::unique(merged.inliers.begin(), merged.inliers.end()),
                         merged.inliers.end());
    setExtent(merged, points);
    out.push_back(std::move(merged));  // line 8; line 9 is `used`
  }
  return out;
}

PipeResult detectPipes(const Points& points, const std::vector<std::size_t>& candidates,
                       const PipeConfig& config) {
  core::quietPclConsole();  // RANSAC prints a line for each degenerate sample
  PIPESCAN_CHECK_GT(config.voxel_m, 0.0);
  PIPESCAN_CHECK_GT(config.normal_radius_m, 0.0);
  PIPESCAN_CHECK_GT(config.radius_m, config.radius_tolerance_m);
  PipeResult out;
  Cloud::Ptr cloud;
  Normals::Ptr normals;
  voxelCopy(points, candidates, config, cloud, normals);
  const std::vector<Run> runs = ransacRuns(cloud, normals, config);

  // Every candidate point goes to the run whose surface it lies nearest, within the band and
  // the run's extent (half a gap beyond each end).
  // The band is asymmetric about the known radius: the fittings' sockets are 6.5 mm proud of
  // the pipe (38.5 against 32 mm), the R-Socket's spigot 7 mm inside it.
  const auto inner = static_cast<float>(config.point_band_inner_m);
  const auto outer = static_cast<float>(config.point_band_outer_m);
  const auto radius = static_cast<float>(config.radius_m);
  const float reach = 0.0f;
  std::vector<int> owner(candidates.size(), -1);
  // Blocks of points side by side; within a point the runs are tried in order, so a tie goes
  // to the first run whatever the threads.
  core::parallelForRanges(candidates.size(), 4096, [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      float residual = std::numeric_limits<float>::infinity();
      const Eigen::Vector3f& p = points[candidates[k]];
      for (std::size_t r = 0; r < runs.size(); ++r) {
        const Axis& a = runs[r].axis;
        const Eigen::Vector3f d = p - a.point;
        const float t = a.direction.dot(d);
        if (t < runs[r].t0 - reach || t > runs[r].t1 + reach) continue;
        const float signed_e = (d - t * a.direction).norm() - radius;
        if (signed_e < -inner || signed_e > outer) continue;
        const float e = std::abs(signed_e);
        if (e < residual) {
          residual = e;
          owner[k] = static_cast<int>(r);
        }
      }
    }
  });
  std::vector<Pipe> pipes(runs.size());
  for (std::size_t k = 0; k < candidates.size(); ++k)
    if (owner[k] >= 0) pipes[owner[k]].inliers.push_back(candidates[k]);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    Pipe& p = pipes[r];
    if (p.inliers.empty()) continue;
    p.point = runs[r].axis.point;
    p.direction = runs[r].axis.direction;
    p.radius = runs[r].axis.radius;
    setExtent(p, points);
    out.detections.push_back(std::move(p));
  }
  // A pipe is judged whole: after merging, cut at fittings, each piece on its own axis, long
  // enough and with enough points.
  for (Pipe& merged : mergePipes(out.detections, points, config)) {
    for (Pipe& p : splitAtFittings(merged, points, config)) {
      refitAxis(p, points, config);
      if (p.length() >= config.min_length_m &&
          p.inliers.size() >= static_cast<std::size_t>(config.min_points) &&
          !fittingPiece(p, points, config))
        out.pipes.push_back(std::move(p));
    }
  }
  // Pipes hidden in part are one again before their interior is judged.
  bridgeGaps(out.pipes, points, candidates, config);
  // The interior first: its margin is measured from the ends RANSAC found, which stop short
  // of the sockets; the extension then walks up to them.
  absorbInterior(out.pipes, points, candidates, config);
  extendToFittings(out.pipes, points, candidates, config);
  return out;
}

}  // namespace pipescan::recognition
