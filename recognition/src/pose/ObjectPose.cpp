#include "pipescan/recognition/pose/ObjectPose.hpp"

#include <pcl/registration/icp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "ModelSearch.hpp"
#include "pipescan/core/Error.hpp"

namespace pipescan::recognition {
namespace {

using Rotation = Eigen::Matrix3d;

struct Seed {
  Eigen::Isometry3d T_object_sensor = Eigen::Isometry3d::Identity();
  double score = 0.0;
};

Eigen::Vector3d centroidOf(const Points& points) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) c += p.cast<double>();
  return points.empty() ? c : Eigen::Vector3d(c / static_cast<double>(points.size()));
}

// The rotation taking the model vectors `a` onto the scan vectors `u` (Kabsch, through
// Eigen's Umeyama without scaling; the origin is one of the points, so no translation).
Rotation alignVectors(const std::vector<Eigen::Vector3d>& a,
                      const std::vector<Eigen::Vector3d>& u) {
  Eigen::Matrix3Xd src(3, a.size() + 1), dst(3, u.size() + 1);
  src.col(0).setZero();
  dst.col(0).setZero();
  for (std::size_t i = 0; i < a.size(); ++i) src.col(i + 1) = a[i], dst.col(i + 1) = u[i];
  return Eigen::umeyama(src, dst, false).topLeftCorner<3, 3>();
}

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

// First guesses T_sensor_object that send model ports along the pipes (Algorithm 2 found
// the pipes that enter the object), each port's socket face at its pipe's extremity: two
// non-parallel pipes fix the rotation up to which ports they enter; one direction leaves the
// turn about it free.
std::vector<Eigen::Isometry3d> pipeSeeds(const std::vector<Eigen::Vector3d>& pipes,
                                         const std::vector<Eigen::Vector3d>& ends,
                                         const std::vector<ObjectPort>& ports,
                                         const PoseConfig& config) {
  std::vector<Eigen::Isometry3d> out;
  if (pipes.empty() || ports.empty()) return out;
  auto seed = [&](const Rotation& R, const std::vector<std::pair<std::size_t, std::size_t>>& on) {
    // on: (pipe, port) pairs; the origin where their socket faces meet the pipes' ends.
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    for (const auto& [pipe, port] : on) t += ends[pipe] - R * ports[port].position_m;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = t / static_cast<double>(on.size());
    out.push_back(T);
  };
  // The most orthogonal pair of pipes.
  std::size_t i1 = 0, i2 = 0;
  double best = 0.0;
  for (std::size_t i = 0; i < pipes.size(); ++i)
    for (std::size_t j = i + 1; j < pipes.size(); ++j) {
      const double s = pipes[i].cross(pipes[j]).norm();
      if (s > best) best = s, i1 = i, i2 = j;
    }
  if (best > std::sin(0.5)) {
    const double angle = angleBetween(pipes[i1], pipes[i2]);
    for (std::size_t a = 0; a < ports.size(); ++a)
      for (std::size_t b = 0; b < ports.size(); ++b) {
        if (a == b) continue;
        const Eigen::Vector3d &pa = ports[a].axis, &pb = ports[b].axis;
        if (std::abs(angleBetween(pa, pb) - angle) > config.pair_angle_tolerance_rad) continue;
        seed(alignVectors({pa, pb, pa.cross(pb)},
                          {pipes[i1], pipes[i2], pipes[i1].cross(pipes[i2])}),
             {{i1, a}, {i2, b}});
      }
    return out;
  }
  // One direction (a pipe, or two collinear ones): each port along it, turned about it.
  const Eigen::Vector3d u = pipes[0].normalized();
  const bool opposite_pair = pipes.size() >= 2 && pipes[0].dot(pipes[1]) < 0;
  for (std::size_t j = 0; j < ports.size(); ++j) {
    const ObjectPort& port = ports[j];
    std::size_t other = ports.size();
    for (std::size_t q = 0; q < ports.size(); ++q)
      if (ports[q].axis.dot(port.axis) < -0.99) other = q;
    if (opposite_pair && other == ports.size()) continue;  // two collinear pipes: opposite ports
    const Rotation R0 = Eigen::Quaterniond::FromTwoVectors(port.axis, u).toRotationMatrix();
    for (int k = 0; k < config.roll_seeds; ++k) {
      const Rotation R = Eigen::AngleAxisd(2 * M_PI * k / config.roll_seeds, u) * R0;
      if (opposite_pair)
        seed(R, {{0, j}, {1, other}});
      else
        seed(R, {{0, j}});
    }
  }
  return out;
}

// The crop seen from the pose: mean truncated squared distance (in tau^2) plus a penalty for
// each connected pipe that enters no port.
double poseScore(const pclcloud::Cloud& crop, const Eigen::Isometry3d& T_object_sensor,
                 const ModelCloud& model, const std::vector<Eigen::Vector3d>& pipes, double tau_m,
                 double pipe_angle_rad) {
  const Eigen::Isometry3f T = T_object_sensor.cast<float>();
  const float tau2 = static_cast<float>(tau_m * tau_m);
  // At most kScorePoints points, evenly through the crop: a guess's rank needs no more.
  constexpr std::size_t kScorePoints = 64;
  const std::size_t stride = std::max<std::size_t>(1, crop.size() / kScorePoints);
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < crop.size(); i += stride, ++n)
    sum += std::min(model.search->nearestSquared(T * crop[i].getVector3fMap()), tau2);
  double score = n == 0 ? 1.0 : sum / (n * tau2);
  if (!model.ports.empty() && !pipes.empty()) {
    const Rotation R = T_object_sensor.rotation().transpose();  // R_sensor_object
    int missed = 0;
    for (const auto& u : pipes) {
      double nearest = M_PI;
      for (const ObjectPort& port : model.ports)
        nearest = std::min(nearest, angleBetween(R * port.axis, u));
      missed += nearest > pipe_angle_rad;
    }
    score += 0.5 * missed / static_cast<double>(pipes.size());
  }
  return score;
}

Eigen::Isometry3d runIcp(const pclcloud::Cloud::Ptr& crop, const ModelCloud& model,
                         const Eigen::Isometry3d& guess, int iterations, double distance_m) {
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ, double> icp;
  icp.setInputSource(crop);
  icp.setInputTarget(model.search->cloud());
  icp.setSearchMethodTarget(model.search->tree(), true);  // one tree per model, shared
  icp.setMaxCorrespondenceDistance(distance_m);
  icp.setMaximumIterations(iterations);
  icp.setTransformationEpsilon(1e-10);
  icp.setEuclideanFitnessEpsilon(1e-12);
  pclcloud::Cloud aligned;
  icp.align(aligned, guess.matrix());
  Eigen::Isometry3d T;
  T.matrix() = icp.getFinalTransformation();
  // Re-orthonormalise: the float product drifts by 1e-7.
  T.linear() = Eigen::Quaterniond(T.rotation()).normalized().toRotationMatrix();
  return T;
}

}  // namespace

PoseFit poseFit(const Points& crop, const Eigen::Isometry3d& T_sensor_object,
                const ModelCloud& model, double inlier_m) {
  const Eigen::Isometry3f T = T_sensor_object.inverse().cast<float>();
  const float inlier2 = static_cast<float>(inlier_m * inlier_m);
  double sum = 0.0;
  std::size_t inliers = 0;
  for (const auto& p : crop) {
    const float d2 = model.search->nearestSquared(T * p);
    if (d2 <= inlier2) sum += d2, ++inliers;
  }
  PoseFit fit;
  fit.overlap = crop.empty() ? 0.0 : static_cast<double>(inliers) / crop.size();
  fit.rms_m = inliers ? std::sqrt(sum / inliers) : 0.0;
  return fit;
}

ObjectPose estimatePose(const Points& crop, const PoseQuery& query, const ModelCloud& model,
                        const PoseConfig& config) {
  if (crop.size() < 10)
    throw core::InputError(core::str("a crop of ", crop.size(), " points is too small for a pose"));
  PIPESCAN_CHECK(config.roll_seeds >= 1 && config.coarse_seeds >= 1);
  const auto thin = pclcloud::voxelGrid(pclcloud::toPcl(crop), config.voxel_m);
  // The coarse runs only need to fall into the right basin: a coarser copy serves them.
  const auto coarse = pclcloud::voxelGrid(thin, config.coarse_voxel_m);
  std::vector<Eigen::Vector3d> pipes;
  for (const auto& u : query.pipe_directions)
    if (u.norm() > 0.5f) pipes.push_back(u.cast<double>().normalized());

  // First guesses, as T_sensor_object: from the pipes, then from the matched view.
  std::vector<Eigen::Vector3d> ends;
  for (std::size_t i = 0; i < query.pipe_directions.size(); ++i)
    if (query.pipe_directions[i].norm() > 0.5f)
      ends.push_back(i < query.pipe_ends.size() ? query.pipe_ends[i].cast<double>()
                                                : query.position.cast<double>());
  std::vector<Eigen::Isometry3d> guesses = pipeSeeds(pipes, ends, model.ports, config);
  std::vector<Rotation> rotations;
  // Each pipe guess's rotation also placed as the other guesses are (an extremity found short
  // of the socket, a pipe end hidden behind the object, would misplace it).
  for (const auto& T : guesses) rotations.push_back(T.rotation());
  if (query.view_guess) {
    const Eigen::Vector3d seen_view = query.view_guess->translation().normalized();
    const Eigen::Vector3d seen_crop = query.position.cast<double>().normalized();
    const Rotation R = Eigen::Quaterniond::FromTwoVectors(seen_view, seen_crop).toRotationMatrix() *
                       query.view_guess->rotation();
    for (int k = 0; k < config.roll_seeds; ++k)
      rotations.push_back(Eigen::AngleAxisd(2 * M_PI * k / config.roll_seeds, seen_crop) * R);
  }
  if (guesses.empty() && rotations.empty())  // no ports, no view: every axis-aligned turn
    for (const Rotation& S : axisRotations()) rotations.push_back(S);
  const Eigen::Vector3d crop_centroid = centroidOf(crop);
  const Eigen::Vector3d model_centroid = centroidOf(model.points);
  for (const Rotation& R : rotations) {
    // The object's origin: the pipes' intersection, or the crop's centroid less the model's.
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = query.at_intersection ? query.position.cast<double>()
                                            : Eigen::Vector3d(crop_centroid - R * model_centroid);
    guesses.push_back(T);
  }
  std::vector<Seed> seeds;
  for (const Eigen::Isometry3d& T_sensor_object : guesses) {
    Seed s{T_sensor_object.inverse(), 0.0};
    s.score = poseScore(*thin, s.T_object_sensor, model, pipes, config.coarse_distance_m,
                        config.pipe_angle_rad);
    seeds.push_back(s);
  }
  // Best first; equal scores keep the order they were made in (the same bytes every run).
  std::stable_sort(seeds.begin(), seeds.end(),
                   [](const Seed& a, const Seed& b) { return a.score < b.score; });
  seeds.resize(std::min<std::size_t>(seeds.size(), config.coarse_seeds));
  for (Seed& s : seeds) {
    s.T_object_sensor = runIcp(coarse, model, s.T_object_sensor, config.coarse_iterations,
                               config.coarse_distance_m);
    s.score = poseScore(*thin, s.T_object_sensor, model, pipes, config.fine_distance_m,
                        config.pipe_angle_rad);
  }
  std::stable_sort(seeds.begin(), seeds.end(),
                   [](const Seed& a, const Seed& b) { return a.score < b.score; });
  const Eigen::Isometry3d T_object_sensor = runIcp(thin, model, seeds.front().T_object_sensor,
                                                   config.fine_iterations, config.fine_distance_m);

  ObjectPose pose;
  pose.class_id = model.class_id;
  pose.T_sensor_object = T_object_sensor.inverse();
  pose.seeds = static_cast<int>(guesses.size());
  Points thin_points;  // the fit on the ICP's own points (one per 8 mm voxel)
  for (const auto& p : *thin) thin_points.push_back(p.getVector3fMap());
  const PoseFit fit = poseFit(thin_points, pose.T_sensor_object, model, config.inlier_m);
  pose.rms_m = fit.rms_m;
  pose.overlap = fit.overlap;
  for (const auto& u : pipes) {
    double nearest = M_PI;
    for (const ObjectPort& port : model.ports)
      nearest = std::min(nearest, angleBetween(pose.T_sensor_object.rotation() * port.axis, u));
    pose.pipe_angle_rad = std::max(pose.pipe_angle_rad, model.ports.empty() ? 0.0 : nearest);
  }
  return pose;
}

}  // namespace pipescan::recognition
