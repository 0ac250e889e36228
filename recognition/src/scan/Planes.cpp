#include "pipescan/recognition/scan/Planes.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>

#include "../PclCloud.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/core/Parallel.hpp"

namespace pipescan::recognition {
namespace {

using pclcloud::Cloud;
using pclcloud::Normals;

}  // namespace

PlaneResult segmentPlanes(const Points& points, const PlaneConfig& config) {
  core::quietPclConsole();  // RANSAC prints a line for each degenerate sample
  PIPESCAN_CHECK_GT(config.voxel_m, 0.0);
  PIPESCAN_CHECK_GT(config.distance_threshold_m, 0.0);
  PlaneResult out;
  out.plane_of.assign(points.size(), -1);
  if (points.empty()) return out;

  const auto voxels = pclcloud::voxelGrid(pclcloud::toPcl(points), config.voxel_m);
  const std::size_t total = voxels->size();
  const Normals normals = pclcloud::normalsOf(voxels, config.normal_radius_m);
  // Points without a normal (isolated) cannot vote for a plane.
  auto rest = std::make_shared<Cloud>();
  auto rest_normals = std::make_shared<Normals>();
  for (std::size_t i = 0; i < voxels->size(); ++i)
    if (pclcloud::finiteNormal(normals[i])) {
      rest->push_back((*voxels)[i]);
      rest_normals->push_back(normals[i]);
    }

  // The voxel points that belong to a plane, per plane (what the full cloud is checked near).
  std::vector<Cloud::Ptr> supports;
  // Planes with normals: a horizontal pipe loop lies in a plane too, but its surface normals
  // turn around the pipes' axes, so only a real wall or floor agrees in position and normal.
  pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> sac;
  sac.setModelType(pcl::SACMODEL_NORMAL_PLANE);
  sac.setNormalDistanceWeight(config.normal_weight);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(config.distance_threshold_m);
  sac.setMaxIterations(config.max_iterations);
  sac.setOptimizeCoefficients(true);
  while (static_cast<int>(out.planes.size()) < config.max_planes && rest->size() >= 3) {
    sac.setInputCloud(rest);
    sac.setInputNormals(rest_normals);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients model;
    sac.segment(inliers, model);
    // Repeated while a plane holds more than a set share of the points (§2.1).
    if (model.values.size() != 4 ||
        static_cast<double>(inliers.indices.size()) <= config.min_share * total)
      break;
    Eigen::Vector4f c(model.values[0], model.values[1], model.values[2], model.values[3]);
    const float norm = c.head<3>().norm();
    if (!(norm > 0) || !c.allFinite()) break;
    c /= norm;
    if (c[3] < 0) c = -c;  // normal toward the sensor at the origin
    out.planes.push_back({c, 0});
    auto support = std::make_shared<Cloud>();
    for (int i : inliers.indices) support->push_back((*rest)[i]);
    supports.push_back(support);
    pclcloud::removeIndices(rest, rest_normals, inliers.indices);
  }

  // Full-resolution removal: within the band of a plane and near that plane's voxel inliers.
  const float band = static_cast<float>(config.distance_threshold_m);
  const float reach2 = static_cast<float>(config.support_radius_m * config.support_radius_m);
  for (std::size_t k = 0; k < out.planes.size(); ++k) {
    pclcloud::SerialKdTree tree;
    tree.setInputCloud(supports[k]);
    const Eigen::Vector4f& c = out.planes[k].coefficients;
    // Blocks of points side by side (a point's answer depends on it and the plane only).
    const std::size_t block = 4096;
    std::vector<std::size_t> taken((points.size() + block - 1) / block, 0);
    core::parallelForRanges(points.size(), block, [&](std::size_t begin, std::size_t end) {
      std::vector<int> index(1);
      std::vector<float> distance2(1);
      for (std::size_t i = begin; i < end; ++i) {
        if (out.plane_of[i] >= 0) continue;
        const Eigen::Vector3f& p = points[i];
        if (std::abs(c.head<3>().dot(p) + c[3]) >= band) continue;
        if (tree.nearestKSearch(pcl::PointXYZ(p.x(), p.y(), p.z()), 1, index, distance2) < 1 ||
            distance2[0] > reach2)
          continue;
        out.plane_of[i] = static_cast<std::int8_t>(k);
        ++taken[begin / block];
      }
    });
    for (std::size_t n : taken) out.planes[k].points += n;
  }
  for (std::size_t i = 0; i < points.size(); ++i)
    if (out.plane_of[i] < 0) out.remaining.push_back(i);
  return out;
}

}  // namespace pipescan::recognition
