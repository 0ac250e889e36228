#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/recognition/database/Preprocess.hpp"

namespace pipescan::recognition {

/// The global descriptors of §2.5 (CVFH, OUR-CVFH) and two baselines (VFH, ESF).
enum class DescriptorType { kCvfh, kOurCvfh, kVfh, kEsf };
constexpr std::array<DescriptorType, 4> kAllDescriptors = {
    DescriptorType::kCvfh, DescriptorType::kOurCvfh, DescriptorType::kVfh, DescriptorType::kEsf};

/// "cvfh", "ourcvfh", "vfh", "esf" (file names and options).
const char* descriptorName(DescriptorType type);
/// "CVFH", "OUR-CVFH", "VFH", "ESF" (pictures and tables).
const char* descriptorTitle(DescriptorType type);
std::optional<DescriptorType> parseDescriptor(const std::string& name);
/// Histogram length: 308 for the VFH family, 640 for ESF.
std::size_t descriptorBins(DescriptorType type);

using Histogram = std::vector<float>;
/// A view's descriptors: CVFH gives one per smooth cluster, OUR-CVFH one per reference frame
/// of each cluster, VFH and ESF exactly one.
using Descriptors = std::vector<Histogram>;

/// Parameters of the PCL estimators, tuned for the default 7 mm voxel grid (sizes scale with
/// it: see recognition/README.md).
struct DescriptorConfig {
  double eps_angle_rad = 0.13;         ///< smooth regions: largest normal angle between neighbours
  double curvature_threshold = 0.06;   ///< points above this curvature seed no smooth region
  double cluster_tolerance_m = 0.021;  ///< smooth regions: neighbour distance (3 voxels)
  double normal_radius_m = 0.025;      ///< normals CVFH re-estimates on the smooth points
  int min_points = 40;                 ///< smallest smooth region
  double axis_ratio = 0.8;             ///< OUR-CVFH: eigenvalue ratio that makes an axis ambiguous
  double min_axis_value = 0.925;       ///< OUR-CVFH: disambiguation threshold of the frame's axes
  /// OUR-CVFH: a region keeps the points within refine_clusters * eps_angle of its mean normal.
  /// Large enough to keep them all: PCL 1.13 divides by zero (NaN frame, then an out-of-range
  /// write) when refinement leaves a region with two points.
  double refine_clusters = 25.0;
  bool normalize_bins = true;  ///< histograms independent of the point count
};

/// Throws core::InputError naming `source` unless every field is finite and in range.
void validateDescriptors(const DescriptorConfig& config, const std::string& source);

/// Describes a preprocessed view in the sensor frame. Deterministic: the same cloud gives the
/// same histograms, on any thread (ESF's sampling uses a fixed per-call stream, not rand()).
/// Throws core::InputError naming `source` when the estimator returns nothing.
Descriptors describe(const PreparedCloud& cloud, DescriptorType type,
                     const DescriptorConfig& config = {}, const std::string& source = "cloud");

/// ESF of PCL 1.13 with its random sampling made deterministic (EsfDescriptor.cpp).
Histogram describeEsf(const Points& points);

}  // namespace pipescan::recognition
