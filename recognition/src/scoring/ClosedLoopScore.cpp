#include "pipescan/recognition/scoring/ClosedLoopScore.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <set>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/Median.hpp"

namespace pipescan::recognition {

std::vector<RangeBin> scoreByRange(const std::vector<std::vector<Observation>>& scans,
                                   const std::vector<std::vector<int>>& given,
                                   const std::vector<double>& edges_m) {
  PIPESCAN_CHECK_EQ(scans.size(), given.size());
  PIPESCAN_CHECK(std::is_sorted(edges_m.begin(), edges_m.end()));
  std::vector<RangeBin> bins(edges_m.size() + 1);
  for (std::size_t b = 0; b < bins.size(); ++b) {
    bins[b].from_m = b == 0 ? 0.0 : edges_m[b - 1];
    bins[b].to_m = b < edges_m.size() ? edges_m[b] : std::numeric_limits<double>::infinity();
  }
  for (std::size_t k = 0; k < scans.size(); ++k)
    for (std::size_t i = 0; i < scans[k].size(); ++i) {
      const Observation& o = scans[k][i];
      if (o.class_id == 0) continue;  // false detections have no range to be right at
      const double range = o.position.norm();
      const std::size_t b =
          std::upper_bound(edges_m.begin(), edges_m.end(), range) - edges_m.begin();
      ++bins[b].observations;
      bins[b].correct += given[k][i] == o.class_id;
    }
  return bins;
}

EndToEndScores scoreEndToEnd(const std::vector<std::vector<Observation>>& scans,
                             const std::vector<std::vector<int>>& given,
                             const std::vector<std::vector<TrueSighting>>& in_view,
                             int min_points) {
  PIPESCAN_CHECK_EQ(scans.size(), given.size());
  PIPESCAN_CHECK_EQ(scans.size(), in_view.size());
  EndToEndScores s;
  s.min_points = min_points;
  for (std::size_t k = 0; k < scans.size(); ++k)
    for (const TrueSighting& v : in_view[k]) {
      if (v.points < static_cast<std::size_t>(min_points) || v.class_id < 1 || v.class_id > 6)
        continue;
      const int c = v.class_id - 1;
      ++s.in_view[c];
      // The scan's candidate matched to this object (the evaluation matches one at most).
      for (std::size_t i = 0; i < scans[k].size(); ++i)
        if (scans[k][i].instance == v.instance) {
          ++s.detected[c];
          s.correct[c] += given[k][i] == v.class_id;
          break;
        }
    }
  int classes = 0;
  double sum = 0;
  for (int c = 0; c < 6; ++c) {
    s.sightings += s.in_view[c];
    s.detections += s.detected[c];
    s.right += s.correct[c];
    if (s.in_view[c] > 0) ++classes, sum += static_cast<double>(s.correct[c]) / s.in_view[c];
  }
  if (s.sightings > 0) {
    s.detection_recall = static_cast<double>(s.detections) / s.sightings;
    s.recognition = static_cast<double>(s.right) / s.sightings;
  }
  if (classes > 0) s.mean_class_recognition = sum / classes;
  return s;
}

ClassScores scoreClasses(const std::vector<std::vector<Observation>>& scans,
                         const std::vector<std::vector<int>>& given) {
  PIPESCAN_CHECK_EQ(scans.size(), given.size());
  ClassScores s;
  for (std::size_t k = 0; k < scans.size(); ++k)
    for (std::size_t i = 0; i < scans[k].size(); ++i) {
      const int truth = scans[k][i].class_id, g = given[k][i];
      if (truth == 0) {
        ++s.false_detections;
        if (g > 0) ++s.false_as[g - 1];
        continue;
      }
      ++s.observations;
      if (g > 0)
        ++s.counts[truth - 1][g - 1];
      else
        ++s.unrecognised[truth - 1];
    }
  const double all = s.observations + s.false_detections;
  int present = 0;
  for (int c = 0; c < 6; ++c) {
    int row = s.unrecognised[c], column = s.false_as[c];
    for (int j = 0; j < 6; ++j) {
      row += s.counts[c][j];
      column += s.counts[j][c];
    }
    const int tp = s.counts[c][c], fn = row - tp, fp = column - tp;
    s.present[c] = row > 0;
    s.recall[c] = row > 0 ? static_cast<double>(tp) / row : 0.0;
    s.precision[c] = column > 0 ? static_cast<double>(tp) / column : 0.0;
    s.accuracy[c] = all > 0 ? (all - fn - fp) / all : 0.0;
    if (!s.present[c]) continue;
    ++present;
    s.mean_recall_percent += 100.0 * s.recall[c];
    s.mean_accuracy += s.accuracy[c];
    s.mean_precision += s.precision[c];
  }
  if (present > 0) {
    s.mean_recall_percent /= present;
    s.mean_accuracy /= present;
    s.mean_precision /= present;
  }
  return s;
}

TrackingScores scoreTracking(const std::vector<std::vector<Observation>>& scans,
                             const TrackingResult& tracking,
                             const std::vector<Eigen::Isometry3d>& T_world_scanner_true,
                             int loop_gap_scans) {
  PIPESCAN_CHECK_EQ(scans.size(), tracking.track_of.size());
  TrackingScores s;
  for (std::size_t k = 1; k < scans.size(); ++k) {
    const auto &prev = scans[k - 1], &cur = scans[k];
    for (std::size_t i = 0; i < cur.size(); ++i)
      for (std::size_t j = 0; j < prev.size(); ++j) {
        const bool paired = tracking.track_of[k][i] == tracking.track_of[k - 1][j];
        // A false detection has no true object to be paired with: such a pairing is counted
        // apart, and as wrong in pairing_precision_all.
        if (cur[i].instance < 0 || prev[j].instance < 0) {
          s.pairings_with_false += paired;
          continue;
        }
        const bool same_object = cur[i].instance == prev[j].instance;
        s.pairings_possible += same_object;
        s.pairings += paired;
        s.pairings_correct += paired && same_object;
      }
  }
  s.pairing_precision = s.pairings > 0 ? static_cast<double>(s.pairings_correct) / s.pairings : 0;
  const int made = s.pairings + s.pairings_with_false;
  s.pairing_precision_all = made > 0 ? static_cast<double>(s.pairings_correct) / made : 0;
  s.pairing_recall =
      s.pairings_possible > 0 ? static_cast<double>(s.pairings_correct) / s.pairings_possible : 0;

  s.tracks = static_cast<int>(tracking.tracks.size());
  int matched = 0, majority = 0;
  std::map<int, std::set<int>> tracks_of_object;
  for (std::size_t t = 0; t < tracking.tracks.size(); ++t) {
    std::map<int, int> objects;
    for (const auto& [k, i] : tracking.tracks[t].observations) {
      const int instance = scans[k][i].instance;
      if (instance < 0) continue;
      ++objects[instance];
      ++matched;
      tracks_of_object[instance].insert(static_cast<int>(t));
    }
    const auto& seen = tracking.tracks[t].observations;
    for (std::size_t o = 1; o < seen.size(); ++o) {
      if (seen[o].first - seen[o - 1].first < loop_gap_scans) continue;
      const int before = scans[seen[o - 1].first][seen[o - 1].second].instance;
      const int now = scans[seen[o].first][seen[o].second].instance;
      if (now < 0) continue;  // a false detection's: among pairings_with_false
      ++s.loop_closures;
      s.loop_closures_wrong += now != before;
    }
    int top = 0;
    for (const auto& [instance, n] : objects) top = std::max(top, n);
    majority += top;
  }
  s.purity = matched > 0 ? static_cast<double>(majority) / matched : 0;
  double fragments = 0;
  for (const auto& [instance, tracks] : tracks_of_object) fragments += tracks.size();
  s.fragmentation = tracks_of_object.empty() ? 0 : fragments / tracks_of_object.size();

  if (!T_world_scanner_true.empty() && !tracking.T_map_scanner.empty()) {
    PIPESCAN_CHECK_EQ(T_world_scanner_true.size(), tracking.T_map_scanner.size());
    const Eigen::Isometry3d T_world_map =
        T_world_scanner_true[0] * tracking.T_map_scanner[0].inverse();
    std::vector<double> errors;
    for (std::size_t k = 0; k < T_world_scanner_true.size(); ++k)
      errors.push_back(((T_world_map * tracking.T_map_scanner[k]).translation() -
                        T_world_scanner_true[k].translation())
                           .norm());
    s.median_position_error_m = core::median(errors);
    s.max_position_error_m = *std::max_element(errors.begin(), errors.end());
  }
  return s;
}

}  // namespace pipescan::recognition
