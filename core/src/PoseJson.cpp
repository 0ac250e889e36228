#include "pipescan/core/PoseJson.hpp"

#include <cmath>
#include <string>
#include <vector>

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

namespace {

// `key` of `j` as exactly `size` numbers; a json exception otherwise, which every reader of a
// file turns into one line naming the file.
std::vector<double> numbers(const nlohmann::json& j, const char* key, std::size_t size) {
  const auto v = j.at(key).get<std::vector<double>>();
  if (v.size() != size)
    throw nlohmann::json::type_error::create(
        302, std::string(key) + " must hold " + std::to_string(size) + " numbers", &j);
  return v;
}

}  // namespace

Eigen::Isometry3d poseFromJson(const nlohmann::json& j) {
  const auto p = numbers(j, "position_m", 3);
  const auto q = numbers(j, "quaternion_xyzw", 4);
  const Eigen::Quaterniond rotation(q[3], q[0], q[1], q[2]);
  // A zero quaternion, or one whose squared norm overflows, has no rotation to normalise to.
  const double n2 = rotation.squaredNorm();
  if (!(n2 > 1e-300 && std::isfinite(n2)))
    throw nlohmann::json::type_error::create(302, "quaternion_xyzw is not a rotation", &j);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return T;
}

}  // namespace pipescan::core
