#pragma once

#include <Eigen/Geometry>

namespace pipescan::core {

/// R = Rz(yaw) Ry(pitch) Rx(roll), angles in radians: the vehicle (Z-Y-X) convention that scene
/// files, trajectories, poses in JSON and the navigation log all use.
Eigen::Matrix3d rotationFromRpy(double roll, double pitch, double yaw);
/// The inverse: (roll, pitch, yaw) in radians, pitch in [-pi/2, pi/2].
Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R);

}  // namespace pipescan::core
