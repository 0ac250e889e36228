// pclcloud::voxelGrid: PCL's voxel grid, also on clouds wider than its 32-bit voxel index.

#include <gtest/gtest.h>
#include <pcl/filters/voxel_grid.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <tuple>
#include <vector>

#include "../../recognition/src/PclCloud.hpp"

namespace pipescan::test {
namespace {

using recognition::pclcloud::Cloud;

Cloud::Ptr blob(std::mt19937& rng, float x, std::size_t n) {
  std::uniform_real_distribution<float> u(-0.05f, 0.05f);  // 1000 voxels of 1 cm, 20 points each
  auto c = std::make_shared<Cloud>();
  for (std::size_t i = 0; i < n; ++i) c->emplace_back(x + u(rng), x + u(rng), x + u(rng));
  return c;
}

Cloud::Ptr pclGrid(const Cloud::Ptr& cloud, float leaf) {
  auto out = std::make_shared<Cloud>();
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*out);
  return out;
}

std::vector<std::tuple<float, float, float>> sorted(const Cloud& c) {
  std::vector<std::tuple<float, float, float>> v;
  for (const auto& p : c) v.emplace_back(p.x, p.y, p.z);
  std::sort(v.begin(), v.end());
  return v;
}

// Each point of `a` and of `b` by its 1 cm voxel (a centroid lies in its own voxel), the same
// voxels in both and each centroid within float rounding of the other's: the points of a
// voxel may be summed in another order.
void expectSameVoxels(const Cloud& a, const Cloud& b) {
  auto key = [](const pcl::PointXYZ& p) {
    return std::make_tuple(std::floor(p.x * 100.0f), std::floor(p.y * 100.0f),
                           std::floor(p.z * 100.0f));
  };
  std::map<std::tuple<float, float, float>, Eigen::Vector3f> va, vb;
  for (const auto& p : a) va[key(p)] = p.getVector3fMap();
  for (const auto& p : b) vb[key(p)] = p.getVector3fMap();
  ASSERT_EQ(va.size(), a.size());
  ASSERT_EQ(va.size(), vb.size());
  for (const auto& [k, p] : va) {
    ASSERT_EQ(vb.count(k), 1u);
    EXPECT_LT((p - vb[k]).norm(), 1e-5f) << p.transpose() << " against " << vb[k].transpose();
  }
}

TEST(VoxelGrid, ACloudPclTakesGetsPclsOwnResult) {
  std::mt19937 rng(3);
  const auto cloud = blob(rng, 0.0f, 20000);
  const auto ours = recognition::pclcloud::voxelGrid(cloud, 0.01);
  const auto theirs = pclGrid(cloud, 0.01f);
  ASSERT_EQ(ours->size(), theirs->size());
  for (std::size_t i = 0; i < ours->size(); ++i)
    EXPECT_EQ(ours->at(i).getVector3fMap(), theirs->at(i).getVector3fMap()) << i;
}

TEST(VoxelGrid, ACloudTooWideForPclsIndexIsStillThinned) {
  // Two blobs at opposite corners of a 40 m cube: 4000^3 voxels of 1 cm is more than 2^31, so
  // PCL returns all 40,000 points. Each blob fits on its own, and no voxel spans both: the result
  // is the union of the two blobs' own grids.
  std::mt19937 rng(4);
  const auto left = blob(rng, -20.0f, 20000), right = blob(rng, 20.0f, 20000);
  auto both = std::make_shared<Cloud>(*left);
  both->insert(both->end(), right->begin(), right->end());
  EXPECT_EQ(pclGrid(both, 0.01f)->size(), both->size());  // what PCL alone does
  const auto ours = recognition::pclcloud::voxelGrid(both, 0.01);
  auto expected = std::make_shared<Cloud>(*pclGrid(left, 0.01f));
  const auto right_grid = pclGrid(right, 0.01f);
  expected->insert(expected->end(), right_grid->begin(), right_grid->end());
  EXPECT_LT(ours->size(), both->size() / 10);
  expectSameVoxels(*ours, *expected);
}

TEST(VoxelGrid, PointsBeyondAnyVoxelIndexAreKeptAsTheyAre) {
  auto far = std::make_shared<Cloud>();
  far->emplace_back(1e30f, 0.0f, 0.0f);
  far->emplace_back(-1e30f, 1.0f, 0.0f);
  EXPECT_EQ(sorted(*recognition::pclcloud::voxelGrid(far, 0.01)), sorted(*far));
}

}  // namespace
}  // namespace pipescan::test
