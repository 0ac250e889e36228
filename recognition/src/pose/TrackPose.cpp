#include "pipescan/recognition/pose/TrackPose.hpp"

#include <Eigen/SVD>
#include <cmath>

#include "pipescan/core/Error.hpp"

namespace pipescan::recognition {

Eigen::Matrix3d meanRotation(const std::vector<Eigen::Matrix3d>& rotations) {
  PIPESCAN_CHECK(!rotations.empty());
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const auto& R : rotations) sum += R;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

FusedPose fuseTrackPose(const std::vector<MapPose>& poses, const ModelSymmetry& symmetry,
                        const TrackPoseConfig& config) {
  std::vector<const MapPose*> good;
  for (const MapPose& p : poses)
    if (p.overlap >= config.min_overlap && p.rms_m <= config.max_rms_m &&
        p.pipe_angle_rad <= config.max_pipe_angle_rad)
      good.push_back(&p);
  FusedPose out;
  out.candidates = static_cast<int>(good.size());
  if (good.empty()) return out;
  auto agree = [&](const MapPose& a, const MapPose& b) {
    return (a.T_map_object.translation() - b.T_map_object.translation()).norm() <=
               config.inlier_distance_m &&
           symmetricAngle(a.T_map_object.rotation(), b.T_map_object.rotation(), symmetry) <=
               config.inlier_angle_rad;
  };
  // The consensus: the pose with most agreeing others (the first of equals: same bytes).
  std::size_t best = 0;
  int best_support = -1;
  for (std::size_t i = 0; i < good.size(); ++i) {
    int support = 0;
    for (const MapPose* q : good) support += agree(*good[i], *q);
    if (support > best_support) best_support = support, best = i;
  }
  const Eigen::Matrix3d R_ref = good[best]->T_map_object.rotation();
  std::vector<Eigen::Matrix3d> rotations;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::vector<const MapPose*> used;
  for (const MapPose* q : good)
    if (agree(*good[best], *q)) {
      used.push_back(q);
      rotations.push_back(nearestEquivalent(R_ref, q->T_map_object.rotation(), symmetry));
      position += q->T_map_object.translation();
    }
  out.valid = true;
  out.used = static_cast<int>(used.size());
  out.T_map_object.linear() = meanRotation(rotations);
  out.T_map_object.translation() = position / static_cast<double>(used.size());
  double d2 = 0, a2 = 0;
  for (const MapPose* q : used) {
    d2 += (q->T_map_object.translation() - out.T_map_object.translation()).squaredNorm();
    const double a =
        symmetricAngle(out.T_map_object.rotation(), q->T_map_object.rotation(), symmetry);
    a2 += a * a;
  }
  out.position_spread_m = std::sqrt(d2 / used.size());
  out.angle_spread_rad = std::sqrt(a2 / used.size());
  return out;
}

}  // namespace pipescan::recognition
