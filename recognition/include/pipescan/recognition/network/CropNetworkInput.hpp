#pragma once

#include <Eigen/Core>
#include <vector>

#include "pipescan/recognition/database/Preprocess.hpp"

namespace pipescan::recognition {

/// How a crop becomes the learned classifier's input: the same function writes the training
/// set (`pipescan dataset`) and feeds the network at run time, so the two cannot drift apart.
struct CropInputConfig {
  int points = 256;     ///< points the network reads (farthest-point sampled, or repeated)
  int min_points = 16;  ///< fewer crop points than this: no class (as an undescribable crop)
};

/// The crop's frame: origin at its centroid, z along the line of sight (scanner to centroid),
/// x along the crop's longest extent across the line of sight (sign: the side holding more
/// of the third moment), y = z x x. A rotation about the line of sight keeps the surface the
/// scanner sees, so this frame removes what the view cannot tell apart (the vehicle's roll and
/// heading) and keeps what it can (which side faces the scanner, the object's size in metres).
struct CropFrame {
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();            ///< scanner frame, m
  Eigen::Matrix3f R_scanner_crop = Eigen::Matrix3f::Identity();  ///< columns: x, y, z axes
};

CropFrame cropFrame(const Points& crop);

/// `config.points` points of the crop in its frame (m), row after row (x y z): farthest-point
/// sampling from the point nearest the centroid (ties to the lower index) when the crop has
/// more, every point then again in order when it has fewer. Empty when the crop has fewer than
/// `config.min_points` points. `chosen`, when given, receives the crop index of each point.
std::vector<float> cropNetworkInput(const Points& crop, const CropInputConfig& config = {},
                                    std::vector<std::size_t>* chosen = nullptr);

}  // namespace pipescan::recognition
