#pragma once

// The few PCL steps several stages share (kept out of the public headers: PCL stays at the edge).

#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <vector>

#include "SerialKdTree.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/recognition/database/Preprocess.hpp"

namespace pipescan::recognition::pclcloud {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Normals = pcl::PointCloud<pcl::Normal>;

inline Cloud::Ptr toPcl(const Points& points) {
  auto cloud = std::make_shared<Cloud>();
  cloud->reserve(points.size());
  for (const auto& p : points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return cloud;
}

/// PCL's voxel grid (one point per occupied cube of `leaf_m`, at the centroid of its points),
/// also on clouds too wide for PCL's 32-bit voxel index (VoxelGrid.cpp).
Cloud::Ptr voxelGrid(const Cloud::Ptr& cloud, double leaf_m);

/// Normals within `radius_m`, turned toward the sensor at the origin (NaN where too few
/// neighbours).
inline Normals normalsOf(const Cloud::Ptr& cloud, double radius_m) {
  Normals normals;
  if (cloud->empty()) return normals;
  // One KD-tree, blocks of points estimated side by side (each normal depends only on its
  // neighbours, so the result is PCL's single-threaded one whatever the threads).
  auto tree = std::make_shared<SerialKdTree>();
  tree->setInputCloud(cloud);
  normals.resize(cloud->size());
  core::parallelForRanges(cloud->size(), 2048, [&](std::size_t begin, std::size_t end) {
    auto indices = std::make_shared<pcl::Indices>();
    for (std::size_t i = begin; i < end; ++i) indices->push_back(static_cast<pcl::index_t>(i));
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(cloud);
    ne.setIndices(indices);
    ne.setSearchMethod(tree);  // already on `cloud`: Feature::initCompute keeps it
    ne.setRadiusSearch(radius_m);
    ne.setViewPoint(0.0f, 0.0f, 0.0f);
    Normals part;
    ne.compute(part);
    for (std::size_t k = 0; k < indices->size(); ++k) normals[(*indices)[k]] = part[k];
  });
  return normals;
}

inline bool finiteNormal(const pcl::Normal& n) {
  return std::isfinite(n.normal_x) && std::isfinite(n.normal_y) && std::isfinite(n.normal_z);
}

/// The points (and their normals) a RANSAC round did not take: the next round looks elsewhere.
inline void removeIndices(Cloud::Ptr& cloud, Normals::Ptr& normals, const std::vector<int>& taken) {
  std::vector<char> is_taken(cloud->size(), 0);
  for (int i : taken) is_taken[i] = 1;
  auto next_cloud = std::make_shared<Cloud>();
  auto next_normals = std::make_shared<Normals>();
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if (!is_taken[i]) {
      next_cloud->push_back((*cloud)[i]);
      next_normals->push_back((*normals)[i]);
    }
  cloud = next_cloud;
  normals = next_normals;
}

}  // namespace pipescan::recognition::pclcloud
