#include "pipescan/recognition/estimation/ObjectEstimation.hpp"

#include <algorithm>
#include <cmath>

#include "pipescan/core/Error.hpp"

namespace pipescan::recognition {
namespace {

bool usable(const Observation& o, std::size_t d, const EstimationConfig& config) {
  if (o.described[d] == 0) return false;
  if (!config.reject) return true;
  return o.prepared_points >= config.min_prepared_points && o.margin[d] >= config.min_margin;
}

// The view's weight: the angle between its line of sight and the nearest counted one's over
// `novel_deg`, at most 1.
double viewWeight(const std::vector<Eigen::Vector3d>& counted, const Eigen::Vector3d& sight,
                  double novel_deg) {
  if (novel_deg <= 0 || counted.empty()) return 1.0;
  double nearest = M_PI;
  for (const Eigen::Vector3d& c : counted)
    nearest = std::min(nearest, std::acos(std::clamp(c.dot(sight), -1.0, 1.0)));
  return std::min(1.0, nearest / (novel_deg * M_PI / 180.0));
}

bool contains(const std::vector<int>& classes, int c) {
  return std::find(classes.begin(), classes.end(), c) != classes.end();
}

}  // namespace

ObservationModel measureObservationModel(const std::vector<std::vector<Observation>>& scans,
                                         std::size_t d, const EstimationConfig& config,
                                         const std::vector<double>& band_margins,
                                         const std::string& source) {
  std::vector<double> starts = {config.reject ? config.min_margin : 1.0};
  for (double m : band_margins) {
    PIPESCAN_CHECK_GT(m, starts.back());
    starts.push_back(m);
  }
  ClassCounts all{};
  std::vector<ClassCounts> per_band(starts.size(), ClassCounts{});
  std::vector<std::size_t> views(starts.size(), 0);
  for (const auto& objects : scans)
    for (const Observation& o : objects) {
      PIPESCAN_CHECK_LT(d, o.described.size());
      if (o.class_id < 1 || o.class_id > 6 || !usable(o, d, config)) continue;
      ++all[o.class_id - 1][o.described[d] - 1];
      // The band it falls in: the last whose start it reaches (a margin under the first
      // start only without rejection, where the first starts at 1, the smallest margin).
      std::size_t b = 0;
      while (b + 1 < starts.size() && o.margin[d] >= starts[b + 1]) ++b;
      ++per_band[b][o.class_id - 1][o.described[d] - 1];
      ++views[b];
    }
  ObservationModel m = observationModelFromCounts(all, source);
  if (!band_margins.empty()) {
    const auto joint = jointProbabilitiesFromCounts(per_band);
    for (std::size_t b = 0; b < starts.size(); ++b)
      m.bands.push_back({starts[b], views[b], joint[b]});
  }
  return m;
}

EstimatedClasses estimateClasses(const std::vector<std::vector<Observation>>& scans,
                                 const TrackingResult& tracking, std::size_t d,
                                 const ObservationModel& model, const EstimationConfig& config) {
  PIPESCAN_CHECK_EQ(scans.size(), tracking.track_of.size());
  std::vector<ClassPosterior> posterior(tracking.tracks.size());
  std::vector<ConnectivityEvidence> evidence(tracking.tracks.size());
  std::vector<std::vector<Eigen::Vector3d>> sights(tracking.tracks.size());  // counted, map frame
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
        // The line of sight from the scanner to the object, in the map as tracking placed it.
        const Eigen::Vector3d sight =
            k < tracking.T_map_scanner.size() && o.position.norm() > 0
                ? Eigen::Vector3d(tracking.T_map_scanner[k].rotation() * o.position.normalized())
                : Eigen::Vector3d::UnitX();
        posterior[t].update(model.forMargin(o.margin[d]), o.described[d],
                            viewWeight(sights[t], sight, config.novel_view_deg));
        sights[t].push_back(sight);
        out.used[k][i] = 1;
      }
      const std::vector<int> compatible =
          evidence[t].compatible(config.min_group_observations, config.min_group_share);
      out.descriptor[k][i] = o.described[d];
      if (posterior[t].observations == 0 && config.reject && config.descriptor_until_kept) {
        // Nothing kept yet: the posterior is the uniform prior, which names no class.
        out.bayesian[k][i] = o.described[d];
        out.semantic[k][i] = contains(compatible, o.described[d]) ? o.described[d] : 0;
        continue;
      }
      out.bayesian[k][i] = posterior[t].mostLikely(all);  // Algorithm 4, line 18
      out.semantic[k][i] = posterior[t].mostLikely(compatible);
    }
  }
  return out;
}

}  // namespace pipescan::recognition
