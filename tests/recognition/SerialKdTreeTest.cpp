// SerialKdTree (recognition/src/SerialKdTree.hpp) must be PCL's KD-tree search without its
// OpenMP regions: the same neighbours, in the same order, at the same distances, so that every
// normal, cluster and RANSAC sample of the pipeline stays what PCL's own tree gives.
#include <gtest/gtest.h>
#include <pcl/features/normal_3d.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <limits>
#include <random>

#include "../../recognition/src/SerialKdTree.hpp"
#include "../../recognition/src/pose/ModelSearch.hpp"

namespace pipescan::recognition {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// A cylinder-and-floor-like cloud with exact duplicates (ties in distance) and a NaN point
// (which both trees must skip, shifting their internal indices).
Cloud::Ptr testCloud() {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  auto cloud = std::make_shared<Cloud>();
  for (int i = 0; i < 3000; ++i) cloud->push_back({u(rng), u(rng), noise(rng)});
  for (int i = 0; i < 3000; ++i) {
    const float a = 3.0f * u(rng);
    cloud->push_back({0.032f * std::cos(a) + noise(rng), u(rng), 0.1f + 0.032f * std::sin(a)});
  }
  for (int i = 0; i < 200; ++i) cloud->push_back((*cloud)[static_cast<std::size_t>(i * 7)]);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud->push_back({nan, nan, nan});
  cloud->is_dense = false;
  return cloud;
}

TEST(SerialKdTree, FindsWhatPclsTreeFindsInItsOrder) {
  const auto cloud = testCloud();
  pcl::search::KdTree<pcl::PointXYZ> pcl_tree;
  pclcloud::SerialKdTree serial;
  pcl_tree.setInputCloud(cloud);
  serial.setInputCloud(cloud);
  std::size_t found = 0;
  for (std::size_t q = 0; q + 1 < cloud->size(); q += 11) {
    const pcl::PointXYZ& p = (*cloud)[q];
    for (const double radius : {0.01, 0.025, 0.08}) {
      pcl::Indices a, b;
      std::vector<float> da, db;
      ASSERT_EQ(pcl_tree.radiusSearch(p, radius, a, da), serial.radiusSearch(p, radius, b, db));
      EXPECT_EQ(a, b) << "query " << q << " radius " << radius;
      EXPECT_EQ(da, db) << "query " << q << " radius " << radius;
      found += a.size();
    }
    pcl::Indices a, b;
    std::vector<float> da, db;
    ASSERT_EQ(pcl_tree.nearestKSearch(p, 12, a, da), serial.nearestKSearch(p, 12, b, db));
    EXPECT_EQ(a, b) << "query " << q;
    EXPECT_EQ(da, db) << "query " << q;
  }
  EXPECT_GT(found, 10000u);  // the queries did find neighbours
}

// The poses' nearest-point query (ModelSearch.hpp) skips PCL's wrapper, not its answer: the
// same index and squared distance as PCL's own tree for points on, near and far from the cloud,
// on a cloud whose NaN point shifts the tree's indices, with and without FLANN's epsilon.
TEST(SerialKdTree, NearestOneIsPclsNearestNeighbour) {
  const auto cloud = testCloud();
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(-0.7f, 0.7f);
  for (const float epsilon : {0.0f, 0.5f}) {
    pcl::search::KdTree<pcl::PointXYZ> pcl_tree;
    pcl_tree.setEpsilon(epsilon);
    pcl_tree.setInputCloud(cloud);
    SerialSearchForIcp fast;
    fast.setEpsilon(epsilon);
    fast.setInputCloud(cloud);
    for (int q = 0; q < 4000; ++q) {
      const pcl::PointXYZ p =
          q % 2 ? (*cloud)[static_cast<std::size_t>(q)] : pcl::PointXYZ(u(rng), u(rng), u(rng));
      pcl::Indices a, b, c;
      std::vector<float> da, db, dc;
      ASSERT_EQ(pcl_tree.nearestKSearch(p, 1, a, da), 1);
      ASSERT_EQ(fast.nearestKSearch(p, 1, b, db), 1);
      ASSERT_EQ(fast.pclNearestKSearch(p, 1, c, dc), 1);
      EXPECT_EQ(a, b) << "query " << q << " epsilon " << epsilon;
      EXPECT_EQ(da, db) << "query " << q << " epsilon " << epsilon;
      EXPECT_EQ(b, c) << "query " << q;
      pcl::index_t i = -1;
      float d2 = -1;
      ASSERT_TRUE(fast.nearestOne(p, i, d2));
      EXPECT_EQ(i, a[0]);
      EXPECT_EQ(d2, da[0]);
    }
  }
  SerialSearchForIcp empty;
  pcl::index_t i = 0;
  float d2 = 0;
  EXPECT_FALSE(empty.nearestOne({0, 0, 0}, i, d2));
}

TEST(SerialKdTree, GivesPclsNormalsBitForBit) {
  const auto cloud = testCloud();
  auto normals = [&](pcl::search::Search<pcl::PointXYZ>::Ptr tree) {
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(cloud);
    ne.setSearchMethod(tree);
    ne.setRadiusSearch(0.025);
    ne.setViewPoint(0.0f, 0.0f, 1.0f);
    pcl::PointCloud<pcl::Normal> out;
    ne.compute(out);
    return out;
  };
  const auto a = normals(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  const auto b = normals(std::make_shared<pclcloud::SerialKdTree>());
  ASSERT_EQ(a.size(), b.size());
  std::size_t finite = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 4; ++k) {
      const float x = a[i].data_n[k], y = b[i].data_n[k];
      EXPECT_TRUE(x == y || (std::isnan(x) && std::isnan(y)))
          << "point " << i << " component " << k;
    }
    finite += std::isfinite(a[i].normal_x);
  }
  EXPECT_GT(finite, a.size() * 9 / 10);
}

}  // namespace
}  // namespace pipescan::recognition
