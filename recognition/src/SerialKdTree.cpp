#include "SerialKdTree.hpp"

// The point of this file: FLANN's `#pragma omp` lines must compile to nothing here.
#ifdef _OPENMP
#error "SerialKdTree.cpp must be built without OpenMP (see SerialKdTree.hpp)"
#endif

#include <pcl/kdtree/impl/kdtree_flann.hpp>
#include <pcl/search/impl/kdtree.hpp>

template class pcl::KdTreeFLANN<pcl::PointXYZ, pipescan::recognition::pclcloud::SerialL2>;
template class pcl::search::KdTree<pcl::PointXYZ, pipescan::recognition::pclcloud::SerialFlann>;
