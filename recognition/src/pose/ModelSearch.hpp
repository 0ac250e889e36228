#pragma once

// A model's KD-tree in the type PCL's ICP asks for, answered by the serial tree.
//
// IterativeClosestPoint searches through a pcl::search::KdTree<PointXYZ>, whose FLANN tree is
// PCL's own instantiation (an OpenMP region per query: SerialKdTree.hpp). Its search methods
// are virtual, so this subclass hands every query to the SerialKdTree instead, and the
// one-nearest queries of ICP and the pose scores to NearestIndex.

#include <flann/algorithms/kdtree_single_index.h>
#include <flann/util/result_set.h>

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <vector>

#include "../PclCloud.hpp"
#include "pipescan/recognition/pose/ModelCloud.hpp"

namespace pipescan::recognition {

// The nearest point of a cloud without PCL's wrapper: KdTreeFLANN::nearestKSearch makes three
// vectors per query (the query point, FLANN's size_t indices, the result set), and ICP makes one
// query per crop point and iteration. This builds FLANN's KDTreeSingleIndex exactly as
// KdTreeFLANN::setInputCloud does (the finite points' x y z in cloud order, 15 points a leaf)
// and asks it with KdTreeFLANN's search parameters and result set, so the tree, the neighbour
// and its distance are PCL's (no point is ever removed, so FLANN's ids are its rows).
class NearestIndex {
 public:
  void build(const pclcloud::Cloud& cloud, float epsilon) {
    index_.reset();
    data_.clear();
    rows_.clear();
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const pcl::PointXYZ& p = cloud[i];
      if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) continue;
      data_.insert(data_.end(), {p.x, p.y, p.z});
      rows_.push_back(static_cast<pcl::index_t>(i));
    }
    params_ = ::flann::SearchParams(-1, epsilon);
    if (rows_.empty()) return;
    index_ = std::make_unique<::flann::KDTreeSingleIndex<pclcloud::SerialL2>>(
        ::flann::Matrix<float>(data_.data(), rows_.size(), 3),
        ::flann::KDTreeSingleIndexParams(15));
    index_->buildIndex();
  }
  void clear() { build(pclcloud::Cloud(), 0.0f); }
  bool ready() const { return static_cast<bool>(index_); }
  /// The nearest point's index in the cloud and its squared distance; false when not ready.
  bool nearest(const pcl::PointXYZ& point, pcl::index_t& index, float& sqr_distance) const {
    if (!index_) return false;
    const float query[3] = {point.x, point.y, point.z};
    ::flann::KNNSimpleResultSet<float> result(1);
    index_->findNeighbors(result, query, params_);
    if (result.size() < 1) return false;
    std::size_t row = 0;
    result.copy(&row, &sqr_distance, 1, params_.sorted);
    index = rows_[row];
    return true;
  }

 private:
  std::vector<float> data_;
  std::vector<pcl::index_t> rows_;
  ::flann::SearchParams params_;
  std::unique_ptr<::flann::KDTreeSingleIndex<pclcloud::SerialL2>> index_;
};

class SerialSearchForIcp : public pcl::search::KdTree<pcl::PointXYZ> {
 public:
  SerialSearchForIcp() : pcl::search::KdTree<pcl::PointXYZ>(false) {}

  void setInputCloud(const PointCloudConstPtr& cloud,
                     const IndicesConstPtr& indices = IndicesConstPtr()) override {
    input_ = cloud;
    indices_ = indices;
    serial_.setEpsilon(getEpsilon());
    serial_.setInputCloud(cloud, indices);
    if (cloud && !indices)
      nearest_.build(*cloud, getEpsilon());
    else
      nearest_.clear();  // a part of a cloud: PCL's own query answers
  }
  int nearestKSearch(const pcl::PointXYZ& point, int k, pcl::Indices& k_indices,
                     std::vector<float>& k_sqr_distances) const override {
    if (k != 1 || !nearest_.ready())
      return serial_.nearestKSearch(point, k, k_indices, k_sqr_distances);
    k_indices.resize(1);
    k_sqr_distances.resize(1);
    return nearest_.nearest(point, k_indices[0], k_sqr_distances[0]) ? 1 : 0;
  }
  /// The nearest point without PCL's vectors (nearestKSearch with k = 1).
  bool nearestOne(const pcl::PointXYZ& point, pcl::index_t& index, float& sqr_distance) const {
    if (nearest_.ready()) return nearest_.nearest(point, index, sqr_distance);
    pcl::Indices k_indices;
    std::vector<float> k_sqr_distances;
    if (serial_.nearestKSearch(point, 1, k_indices, k_sqr_distances) < 1) return false;
    index = k_indices[0];
    sqr_distance = k_sqr_distances[0];
    return true;
  }
  /// The reference: PCL's own nearestKSearch on the same tree.
  int pclNearestKSearch(const pcl::PointXYZ& point, int k, pcl::Indices& k_indices,
                        std::vector<float>& k_sqr_distances) const {
    return serial_.nearestKSearch(point, k, k_indices, k_sqr_distances);
  }
  int radiusSearch(const pcl::PointXYZ& point, double radius, pcl::Indices& k_indices,
                   std::vector<float>& k_sqr_distances, unsigned int max_nn = 0) const override {
    return serial_.radiusSearch(point, radius, k_indices, k_sqr_distances, max_nn);
  }

 private:
  pclcloud::SerialKdTree serial_;
  NearestIndex nearest_;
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
    pcl::index_t index = 0;
    float d2 = 0;
    if (!tree_->nearestOne(pcl::PointXYZ(p.x(), p.y(), p.z()), index, d2))
      return std::numeric_limits<float>::infinity();
    return d2;
  }

 private:
  pclcloud::Cloud::Ptr cloud_;
  std::shared_ptr<SerialSearchForIcp> tree_;
};

}  // namespace pipescan::recognition
