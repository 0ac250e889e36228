// The cylinder geometry the pipe steps share: a pipe's extent, its own radius and axis fitted
// to its points, and Algorithm 1's collinear and overlapping tests (§2.3).
#include <pcl/point_types.h>
#include <pcl/sample_consensus/sac_model_circle.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>
#include <utility>

#include "../PclCloud.hpp"
#include "PipeSteps.hpp"
#include "pipescan/core/Median.hpp"

namespace pipescan::recognition::pipes {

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

namespace {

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

}  // namespace

float medianAbs(std::vector<float> e) {
  for (float& x : e) x = std::abs(x);
  return core::upperMedian(std::move(e));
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

// No fit when the axis already fits within `good_enough`, m.
AxisFit fitAxis(const Pipe& pipe, const Points& points, const PipeConfig& config,
                float good_enough) {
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
  if (config.cuts.body_min_radius_m <= 0 || pipe.length() >= config.cuts.body_max_length_m)
    return false;
  return refitRadius(pipe, points) > config.cuts.body_min_radius_m;
}

float along(const Pipe& pipe, const Eigen::Vector3f& p) {
  return pipe.direction.dot(p - pipe.point);
}

// Algorithm 1, line 6: Colinear(Pj, Pk).
bool collinear(const Pipe& a, const Pipe& b, const PipeConfig& config) {
  return std::abs(a.direction.dot(b.direction)) >= std::cos(config.merge.angle_rad) &&
         axisDistance(a, b.point) <= config.merge.offset_m &&
         axisDistance(b, a.point) <= config.merge.offset_m;
}

// Algorithm 1, line 6: Colinear(Pj, Pk) and Overlapped(Pj, Pk).
bool duplicates(const Pipe& a, const Pipe& b, const PipeConfig& config) {
  if (!collinear(a, b, config)) return false;
  const float a0 = along(a, a.ends[0]), a1 = along(a, a.ends[1]);
  const float b0 = std::min(along(a, b.ends[0]), along(a, b.ends[1]));
  const float b1 = std::max(along(a, b.ends[0]), along(a, b.ends[1]));
  const float gap = std::max(b0 - a1, a0 - b1);  // negative when they overlap
  return gap < config.merge.overlap_m;
}

}  // namespace pipescan::recognition::pipes
