// PCL 1.13's ESF draws its point triples with rand() after srand(time(nullptr)): results change
// from one second to the next and race between threads. This file compiles PCL's own ESF for a
// point type of ours with those two calls pointed at a per-call stream, so a cloud always gets
// the same histogram. The point type is ours so that no symbol collides with libpcl_features.
// Everything PCL's esf.h and impl/esf.hpp include comes first, so that the two macros below
// reach only the ESF code itself (esf.h pulls in its implementation under PCL_NO_PRECOMPILE).
#define PCL_NO_PRECOMPILE
#include <pcl/common/distances.h>
#include <pcl/common/transforms.h>
#include <pcl/features/feature.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cstdlib>
#include <ctime>
#include <vector>

#include "pipescan/core/Random.hpp"
#include "pipescan/recognition/database/Descriptors.hpp"

namespace pipescan::recognition::esf_detail {

struct EIGEN_ALIGN16 Point {
  PCL_ADD_POINT4D;
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};

// ESF's sampling stream: reset at the start of every computation, one per thread.
thread_local core::Rng stream(0);
void seed() {
  stream = core::Rng(0x45534631);  // "ESF1"
}
int next() {
  return static_cast<int>(stream.below(static_cast<std::uint64_t>(RAND_MAX) + 1));
}

}  // namespace pipescan::recognition::esf_detail

POINT_CLOUD_REGISTER_POINT_STRUCT(pipescan::recognition::esf_detail::Point,
                                  (float, x, x)(float, y, y)(float, z, z))

#define srand(x) ::pipescan::recognition::esf_detail::seed()
#define rand() ::pipescan::recognition::esf_detail::next()
#include <pcl/features/esf.h>
#undef rand
#undef srand

namespace pipescan::recognition {

Histogram describeEsf(const Points& points) {
  using Point = esf_detail::Point;
  auto cloud = std::make_shared<pcl::PointCloud<Point>>();
  cloud->reserve(points.size());
  for (const auto& p : points) {
    Point q;
    q.x = p.x();
    q.y = p.y();
    q.z = p.z();
    cloud->push_back(q);
  }
  pcl::ESFEstimation<Point, pcl::ESFSignature640> esf;
  esf.setInputCloud(cloud);
  pcl::PointCloud<pcl::ESFSignature640> out;
  esf.compute(out);
  if (out.empty()) return {};
  return Histogram(out[0].histogram, out[0].histogram + 640);
}

}  // namespace pipescan::recognition
