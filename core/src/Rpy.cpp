#include "pipescan/core/Rpy.hpp"

#include <algorithm>
#include <cmath>

namespace pipescan::core {

Eigen::Matrix3d rotationFromRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R) {
  // Pitch at +-90 degrees (an elbow turned upright): roll and yaw turn about one axis, and the
  // general formulas divide zeros by zeros. Roll is 0 there, yaw takes the whole turn.
  if (std::abs(R(2, 0)) > 1.0 - 1e-12)
    return {0.0, R(2, 0) < 0 ? M_PI / 2 : -M_PI / 2, std::atan2(-R(0, 1), R(1, 1))};
  return {std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
          std::atan2(R(1, 0), R(0, 0))};
}

}  // namespace pipescan::core
