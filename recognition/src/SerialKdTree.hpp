#pragma once

// PCL's KD-tree search without OpenMP.
//
// PCL 1.13 answers every single-point query through FLANN's batch API, which opens an OpenMP
// parallel region per call (flann/algorithms/nn_index.h: `#pragma omp parallel
// num_threads(params.cores)`, with one core). Each region ends in a barrier whose futex wake is
// a system call even for a team of one, and normal estimation, RANSAC's sample search and
// Euclidean clustering make one query per point: on the 2-core VM of `pipescan bench
// pipeline` 40 % of a scan went to libgomp and futex calls. The same PCL and FLANN code,
// instantiated in SerialKdTree.cpp (built without OpenMP) for a distance type of ours so that
// it cannot be confused with PCL's own instantiation, finds the same neighbours in the same
// order without them.

#include <flann/algorithms/dist.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

namespace pipescan::recognition::pclcloud {

/// FLANN's L2_Simple under a name of ours (the same arithmetic).
struct SerialL2 : ::flann::L2_Simple<float> {};

using SerialFlann = pcl::KdTreeFLANN<pcl::PointXYZ, SerialL2>;

/// A drop-in for pcl::search::KdTree<pcl::PointXYZ>.
using SerialKdTree = pcl::search::KdTree<pcl::PointXYZ, SerialFlann>;

}  // namespace pipescan::recognition::pclcloud

extern template class pcl::KdTreeFLANN<pcl::PointXYZ, pipescan::recognition::pclcloud::SerialL2>;
extern template class pcl::search::KdTree<pcl::PointXYZ,
                                          pipescan::recognition::pclcloud::SerialFlann>;
