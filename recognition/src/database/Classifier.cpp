#include "pipescan/recognition/database/Classifier.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "pipescan/core/Error.hpp"
#include "pipescan/recognition/database/ChiSquare.hpp"

namespace pipescan::recognition {

namespace {

// The views by distance from the query (ties by index); a view that can be neither among the
// k nearest nor its class's nearest is at infinity.
std::vector<std::pair<double, std::size_t>> rankViews(const Descriptors& query,
                                                      const ViewDatabase& db, DescriptorType type,
                                                      int k) {
  std::map<int, double> class_best;
  std::vector<double> nearest;  // the k smallest so far, ascending
  std::vector<std::pair<double, std::size_t>> by_distance(db.views.size());
  for (std::size_t i = 0; i < db.views.size(); ++i) {
    const auto found = class_best.find(db.views[i].class_id);
    const double of_class =
        found == class_best.end() ? std::numeric_limits<double>::infinity() : found->second;
    const double kth = static_cast<int>(nearest.size()) < k
                           ? std::numeric_limits<double>::infinity()
                           : nearest.back();
    const double d = viewDistanceWithin(query, db.views[i].of(type), std::max(kth, of_class));
    by_distance[i] = {d, i};
    if (!std::isfinite(d)) continue;
    if (d < of_class) class_best[db.views[i].class_id] = d;
    nearest.insert(std::upper_bound(nearest.begin(), nearest.end(), d), d);
    if (static_cast<int>(nearest.size()) > k) nearest.pop_back();
  }
  std::sort(by_distance.begin(), by_distance.end());
  return by_distance;
}

}  // namespace

Classification classify(const Descriptors& query, const ViewDatabase& db, DescriptorType type,
                        const ClassifyConfig& config) {
  PIPESCAN_CHECK(!db.views.empty());
  if (config.k < 1) throw core::InputError(core::str("k must be 1 or more (got ", config.k, ")"));
  // An empty, NaN or all-zero query would still rank the classes (class 1 at distance inf):
  // refuse it instead.
  if (query.empty())
    throw core::InputError(core::str("the query has no ", descriptorTitle(type), " descriptor"));
  for (const auto& h : query) {
    bool any = false;
    for (float v : h) {
      if (!std::isfinite(v) || v < 0)
        throw core::InputError(core::str("a query ", descriptorTitle(type),
                                         " descriptor has a bin that is negative or not finite"));
      any = any || v > 0;
    }
    if (!any)
      throw core::InputError(
          core::str("a query ", descriptorTitle(type), " descriptor is all zero"));
  }
  for (const auto& h : query)
    if (h.size() != descriptorBins(type))
      throw core::InputError(core::str("a query descriptor has ", h.size(), " bins but ",
                                       descriptorTitle(type), " has ", descriptorBins(type),
                                       " (descriptor type mismatch)"));
  // Every view: chi-square is no metric a tree could prune with (docs/recognition.md, "PCL 1.13
  // traps"). What decides is only the k nearest views and each class's nearest, so a view's
  // sum stops (infinity) once it passes both the k-th nearest so far and its class's nearest
  // so far: the distances that decide are the full sums, the result that of every sum.
  const std::vector<std::pair<double, std::size_t>> by_distance =
      rankViews(query, db, type, config.k);

  std::map<int, ClassScore> scores;
  for (const auto& k : db.config.classes)
    scores[k.id] = {k.id, std::numeric_limits<double>::infinity(), 0};
  for (std::size_t r = 0; r < by_distance.size(); ++r) {
    ClassScore& s = scores[db.views[by_distance[r].second].class_id];
    s.distance = std::min(s.distance, by_distance[r].first);
    if (r < static_cast<std::size_t>(config.k)) ++s.votes;
  }
  Classification out;
  for (const auto& [id, s] : scores) out.ranking.push_back(s);
  std::sort(out.ranking.begin(), out.ranking.end(), [](const ClassScore& a, const ClassScore& b) {
    if (a.votes != b.votes) return a.votes > b.votes;
    if (a.distance != b.distance) return a.distance < b.distance;
    return a.class_id < b.class_id;
  });
  out.class_id = out.ranking.front().class_id;
  out.distance = by_distance.front().first;
  out.view = by_distance.front().second;
  return out;
}

}  // namespace pipescan::recognition
