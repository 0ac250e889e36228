#include "pipescan/recognition/estimation/ObjectEstimation.hpp"

#include "pipescan/core/Error.hpp"

namespace pipescan::recognition {
namespace {

bool usable(const Observation& o, std::size_t d, const EstimationConfig& config) {
  if (o.described[d] == 0) return false;
  if (!config.reject) return true;
  return o.prepared_points >= config.min_prepared_points && o.margin[d] >= config.min_margin;
}

}  // namespace

EstimatedClasses estimateClasses(const std::vector<std::vector<Observation>>& scans,
                                 const TrackingResult& tracking, std::size_t d,
                                 const ObservationModel& model, const EstimationConfig& config) {
  PIPESCAN_CHECK_EQ(scans.size(), tracking.track_of.size());
  std::vector<ClassPosterior> posterior(tracking.tracks.size());
  std::vector<ConnectivityEvidence> evidence(tracking.tracks.size());
  EstimatedClasses out;
  const std::vector<int> all = {1, 2, 3, 4, 5, 6};  // Algorithm 4, line 2
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const auto& objects = scans[k];
    PIPESCAN_CHECK_EQ(objects.size(), tracking.track_of[k].size());
    out.descriptor.emplace_back(objects.size(), 0);
    out.bayesian.emplace_back(objects.size(), 0);
    out.semantic.emplace_back(objects.size(), 0);
    out.used.emplace_back(objects.size(), 0);
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const Observation& o = objects[i];
      PIPESCAN_CHECK_LT(d, o.described.size());
      const int t = tracking.track_of[k][i];
      // The connectivity is the segmentation's, whatever the descriptor made of the crop.
      evidence[t].add(o.group);
      if (usable(o, d, config)) {
        posterior[t].update(model, o.described[d]);
        out.used[k][i] = 1;
      }
      out.descriptor[k][i] = o.described[d];
      out.bayesian[k][i] = posterior[t].mostLikely(all);  // Algorithm 4, line 18
      out.semantic[k][i] = posterior[t].mostLikely(
          evidence[t].compatible(config.min_group_observations, config.min_group_share));
    }
  }
  return out;
}

}  // namespace pipescan::recognition
