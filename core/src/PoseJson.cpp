#include "pipescan/core/PoseJson.hpp"

#include <algorithm>
#include <cmath>

namespace pipescan::core {

nlohmann::json poseJson(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  const Eigen::Matrix3d R = T.linear();
  // Z-Y-X (yaw, pitch, roll), the vehicle convention.
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const Eigen::Vector3d p = T.translation();
  return {{"position_m", {p.x(), p.y(), p.z()}},
          {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}},
          {"rpy_deg", {roll * 180 / M_PI, pitch * 180 / M_PI, yaw * 180 / M_PI}}};
}

Eigen::Isometry3d poseFromJson(const nlohmann::json& j) {
  const auto p = j.at("position_m").get<std::vector<double>>();
  const auto q = j.at("quaternion_xyzw").get<std::vector<double>>();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::Quaterniond(q.at(3), q.at(0), q.at(1), q.at(2)).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.at(0), p.at(1), p.at(2));
  return T;
}

}  // namespace pipescan::core
