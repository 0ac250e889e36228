#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pipescan/core/LabelledCloud.hpp"

namespace pipescan::recognition {

/// Points of a view in the sensor frame (sensor at the origin, as CVFH and OUR-CVFH assume).
using Points = std::vector<Eigen::Vector3f>;

/// The one preprocessing path of database views, test views and scene crops (§2.5, §5.2).
struct PreprocessConfig {
  double voxel_m = 0.007;          ///< voxel grid leaf: the resolution of §5.2
  int outlier_neighbours = 12;     ///< statistical outlier removal: neighbours looked at
  double outlier_sigma = 3.0;      ///< ... a point beyond mean + sigma * stddev is removed
  double normal_radius_m = 0.025;  ///< normal estimation radius (about 3.5 voxels)
};

/// Throws core::InputError naming `source` unless every field is finite and in range (a voxel
/// or radius of 0 once reached PCL, whose normal estimation then crashed).
void validatePreprocess(const PreprocessConfig& config, const std::string& source);

/// A preprocessed view: voxel-filtered points with unit normals turned toward the sensor and
/// their surface curvature (what CVFH splits smooth regions by). Points whose normal could
/// not be estimated are dropped.
struct PreparedCloud {
  Points points;
  Points normals;
  std::vector<float> curvature;
};

/// Checks that a view can be described: not empty, every coordinate finite. Throws
/// core::InputError naming `source` (a file, or a view's name).
void checkPoints(const Points& points, const std::string& source);

/// Voxel grid, outlier removal, normals. Throws core::InputError (naming `source`) when fewer
/// than 10 points are left.
PreparedCloud preprocess(const Points& points, const PreprocessConfig& config = {},
                         const std::string& source = "cloud");

/// The x y z of a labelled cloud (a simulated or a real scan).
Points cloudPoints(const core::LabelledCloud& cloud);

}  // namespace pipescan::recognition
