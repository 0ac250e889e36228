// The voxel grid every stage thins its clouds with, on clouds of any extent.
//
// pcl::VoxelGrid numbers its voxels with 32-bit integers and, when the cloud's extent over the
// leaf would overflow them (a box over about 12.9 m on each side at 1 cm), warns and returns
// the cloud unfiltered: a scan that sees far walls, or a cloud with a few wild points, then
// goes to normal estimation at full density, and a cluster of repeated points makes every
// neighbour search in it as long as the cluster. Such a cloud is cut here into slabs at voxel
// boundaries along its widest axis until each fits, and each slab is filtered by PCL: every
// voxel lies in one slab, so the result holds the voxels PCL would give with a wider index.
// A cloud that fits is PCL's own call, unchanged.

#include <cmath>
#include <cstdint>
#include <limits>

#include "PclCloud.hpp"

namespace pipescan::recognition::pclcloud {
namespace {

constexpr double kMaxIndex = std::numeric_limits<std::int32_t>::max();

// PCL's own voxel coordinate of a value: floor(value * (1 / leaf)), in float.
double voxelIndex(float value, float inverse_leaf) {
  return std::floor(value * inverse_leaf);
}

// Whether pcl::VoxelGrid filters `cloud` rather than return it whole: its own test, in its own
// float arithmetic (voxel_grid.hpp, applyFilter), so a cloud it takes is always given to it.
bool pclIndexFits(const Eigen::Array3f& min, const Eigen::Array3f& max, float inverse_leaf) {
  double voxels = 1.0;
  for (int a = 0; a < 3; ++a) {
    const float span = (max[a] - min[a]) * inverse_leaf;
    if (!(span < 4e9f)) return false;
    voxels *= static_cast<double>(static_cast<std::int64_t>(span) + 1);
  }
  return voxels <= kMaxIndex;
}

Cloud::Ptr pclVoxelGrid(const Cloud::Ptr& cloud, float leaf) {
  auto out = std::make_shared<Cloud>();
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*out);
  return out;
}

void voxelGridInto(const Cloud::Ptr& cloud, float leaf, Cloud& out) {
  if (cloud->empty()) return;
  const float inverse_leaf = 1.0f / leaf;
  Eigen::Array3f min = cloud->front().getArray3fMap(), max = min;
  for (const auto& p : *cloud) {
    min = min.min(p.getArray3fMap());
    max = max.max(p.getArray3fMap());
  }
  const Eigen::Array3d low_index(voxelIndex(min.x(), inverse_leaf),
                                 voxelIndex(min.y(), inverse_leaf),
                                 voxelIndex(min.z(), inverse_leaf));
  const Eigen::Array3d high_index(voxelIndex(max.x(), inverse_leaf),
                                  voxelIndex(max.y(), inverse_leaf),
                                  voxelIndex(max.z(), inverse_leaf));
  // Voxel coordinates that overflow an int themselves (points beyond 2e7 m at 1 cm, or not
  // finite) cannot be given to PCL: left unfiltered, as PCL leaves them. No scanner sees them.
  if (!(low_index.abs().maxCoeff() < kMaxIndex && high_index.abs().maxCoeff() < kMaxIndex)) {
    out.insert(out.end(), cloud->begin(), cloud->end());
    return;
  }
  Eigen::Index axis = 0;
  const double widest = (high_index - low_index).maxCoeff(&axis);
  if (pclIndexFits(min, max, inverse_leaf) || widest < 1.0) {
    const Cloud::Ptr part = pclVoxelGrid(cloud, leaf);
    out.insert(out.end(), part->begin(), part->end());
    return;
  }
  // Cut between two voxels: each voxel's points stay together.
  const double cut = low_index[axis] + std::floor(widest / 2.0);
  auto below = std::make_shared<Cloud>(), above = std::make_shared<Cloud>();
  for (const auto& p : *cloud)
    (voxelIndex(p.data[axis], inverse_leaf) <= cut ? below : above)->push_back(p);
  voxelGridInto(below, leaf, out);
  voxelGridInto(above, leaf, out);
}

}  // namespace

Cloud::Ptr voxelGrid(const Cloud::Ptr& cloud, double leaf_m) {
  const auto leaf = static_cast<float>(leaf_m);
  auto out = std::make_shared<Cloud>();
  voxelGridInto(cloud, leaf, *out);
  return out;
}

}  // namespace pipescan::recognition::pclcloud
