#include "pipescan/recognition/scan/ViewCrop.hpp"

#include <limits>
#include <numeric>

namespace pipescan::recognition {

Points cropLikeScan(const Points& view, const Eigen::Vector3f& object_origin,
                    const PipeConfig& pipe_config, const SegmentationConfig& segmentation,
                    double max_distance_m) {
  // A lone object has no floor or wall: every point is a candidate for pipes and objects.
  std::vector<std::size_t> all(view.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  const PipeResult pipes = detectPipes(view, all, pipe_config);
  const auto candidates = segmentObjects(view, all, pipes.pipes, segmentation);
  const ObjectCandidate* best = nullptr;
  double nearest = max_distance_m;
  for (const auto& c : candidates) {
    const double d = (c.position - object_origin).norm();
    if (d < nearest) {
      nearest = d;
      best = &c;
    }
  }
  Points out;
  if (best)
    for (std::size_t i : best->crop) out.push_back(view[i]);
  return out;
}

}  // namespace pipescan::recognition
