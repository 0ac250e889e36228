#include "pipescan/core/PoseJson.hpp"

#include <cmath>

#include "pipescan/core/Rpy.hpp"

namespace pipescan::core {

nlohmann::json poseJson(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  const Eigen::Vector3d rpy = rpyFromRotation(T.linear());
  const double roll = rpy.x(), pitch = rpy.y(), yaw = rpy.z();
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
