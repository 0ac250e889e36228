#pragma once

// A model's KD-tree in the type PCL's ICP asks for, answered by the serial tree.
//
// IterativeClosestPoint searches through a pcl::search::KdTree<PointXYZ>, whose FLANN tree is
// PCL's own instantiation (an OpenMP region per query: SerialKdTree.hpp). Its search methods
// are virtual, so this subclass hands every query to the SerialKdTree instead.

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "../PclCloud.hpp"
#include "pipescan/recognition/pose/ModelCloud.hpp"

namespace pipescan::recognition {

class SerialSearchForIcp : public pcl::search::KdTree<pcl::PointXYZ> {
 public:
  SerialSearchForIcp() : pcl::search::KdTree<pcl::PointXYZ>(false) {}

  void setInputCloud(const PointCloudConstPtr& cloud,
                     const IndicesConstPtr& indices = IndicesConstPtr()) override {
    input_ = cloud;
    indices_ = indices;
    serial_.setEpsilon(getEpsilon());
    serial_.setInputCloud(cloud, indices);
  }
  int nearestKSearch(const pcl::PointXYZ& point, int k, pcl::Indices& k_indices,
                     std::vector<float>& k_sqr_distances) const override {
    return serial_.nearestKSearch(point, k, k_indices, k_sqr_distances);
  }
  int radiusSearch(const pcl::PointXYZ& point, double radius, pcl::Indices& k_indices,
                   std::vector<float>& k_sqr_distances, unsigned int max_nn = 0) const override {
    return serial_.radiusSearch(point, radius, k_indices, k_sqr_distances, max_nn);
  }

 private:
  pclcloud::SerialKdTree serial_;
};

class ModelSearch {
 public:
  /// `epsilon`: FLANN's approximate search, a neighbour within (1 + epsilon) times the nearest
  /// one's distance.
  explicit ModelSearch(const Points& points, float epsilon = 0.0f)
      : cloud_(pclcloud::toPcl(points)), tree_(std::make_shared<SerialSearchForIcp>()) {
    tree_->setEpsilon(epsilon);
    tree_->setInputCloud(cloud_);
  }
  const pclcloud::Cloud::Ptr& cloud() const { return cloud_; }
  const std::shared_ptr<SerialSearchForIcp>& tree() const { return tree_; }
  /// Squared distance to the nearest model point, m^2.
  float nearestSquared(const Eigen::Vector3f& p) const {
    pcl::Indices index(1);
    std::vector<float> d2(1);
    if (tree_->nearestKSearch(pcl::PointXYZ(p.x(), p.y(), p.z()), 1, index, d2) < 1)
      return std::numeric_limits<float>::infinity();
    return d2[0];
  }

 private:
  pclcloud::Cloud::Ptr cloud_;
  std::shared_ptr<SerialSearchForIcp> tree_;
};

}  // namespace pipescan::recognition
