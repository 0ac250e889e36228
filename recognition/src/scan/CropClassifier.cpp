#include "pipescan/recognition/scan/CropClassifier.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "pipescan/core/Error.hpp"

namespace pipescan::recognition {

std::vector<std::string> classifierNames(const std::vector<CropClassifier>& classifiers) {
  std::vector<std::string> names;
  for (const CropClassifier& c : classifiers) names.push_back(c.name);
  return names;
}

std::vector<std::pair<std::string, std::string>> classifierFingerprints(
    const std::vector<CropClassifier>& classifiers) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const CropClassifier& c : classifiers)
    if (!c.fingerprint.empty()) out.emplace_back(c.name, c.fingerprint);
  return out;
}

std::string classifierNameProblem(const std::string& name) {
  if (name.empty() || name.size() > 32) return "a classifier's name has 1 to 32 characters";
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_'))
      return core::str("classifier name '", core::printable(name),
                       "': only a-z, 0-9, '-' and '_' (it names files and keys)");
  if (parseDescriptor(name)) return core::str("classifier name '", name, "' is a descriptor's");
  return {};
}

Classification classificationFromScores(const std::vector<double>& scores,
                                        const std::string& classifier, const std::string& crop_id) {
  auto fail = [&](const std::string& why) {
    throw ClassifierError(core::str("classifier '", classifier, "' on ", crop_id, ": ", why));
  };
  if (scores.size() != 6)
    fail(core::str("returned ", scores.size(), " scores, not 6 (one per class id 1..6)"));
  for (std::size_t c = 0; c < scores.size(); ++c)
    if (!std::isfinite(scores[c]) || scores[c] < 0)
      fail(core::str("score of class ", c + 1, " is ", scores[c],
                     " (scores are finite and non-negative: probabilities or votes)"));
  const double sum = std::accumulate(scores.begin(), scores.end(), 0.0);
  if (!(sum > 0)) fail("every score is 0");
  Classification out;
  out.from_view = false;
  for (std::size_t c = 0; c < scores.size(); ++c)
    out.ranking.push_back({static_cast<int>(c + 1), scores[c] > 0 ? sum / scores[c] : 1e300, 0});
  // Best first; a tie goes to the lower class id, so the answer does not depend on the order
  // the classifier was called in.
  std::stable_sort(
      out.ranking.begin(), out.ranking.end(),
      [](const ClassScore& a, const ClassScore& b) { return a.distance < b.distance; });
  out.class_id = out.ranking.front().class_id;
  out.distance = out.ranking.front().distance;
  return out;
}

}  // namespace pipescan::recognition
