#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipescan/recognition/database/Classifier.hpp"
#include "pipescan/recognition/database/Preprocess.hpp"

namespace pipescan::recognition {

/// A classifier of crops from outside the pipeline (a lab's own method, a learned model): it
/// answers for each crop the descriptors answer for, and the closed loop treats it as one more
/// descriptor (its own P(Z|X), its own rows).
struct CropClassifier {
  /// Its key in every output: 1 to 32 of a-z 0-9 - _, and not a descriptor's name.
  std::string name;
  /// A crop's points (scanner frame, m; the crop as the pipeline cut it, before the database's
  /// preprocessing) and an id naming it in errors -> one score per class id 1..6: non-negative,
  /// finite, not all zero (probabilities or votes; the class is the highest).
  std::function<std::vector<double>(const Points& crop, const std::string& crop_id)> classify;
  /// What else tells its answers apart (a weights file's hash), part of every output key;
  /// empty: known by its name alone.
  std::string fingerprint;
};

/// A classifier that failed (raised, died, hung, or answered something that is not six
/// scores): an environment failure of the run (exit 1), not bad input.
class ClassifierError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The classifiers' names, in order.
std::vector<std::string> classifierNames(const std::vector<CropClassifier>& classifiers);

/// The classifiers' fingerprints by name (only those that have one): for output keys.
std::vector<std::pair<std::string, std::string>> classifierFingerprints(
    const std::vector<CropClassifier>& classifiers);

/// Why `name` cannot name a classifier, or "".
std::string classifierNameProblem(const std::string& name);

/// The scores as the pipeline's Classification: the classes ranked by score, each with the
/// distance 1 / (its share of the scores), so that the margin the estimation reads (second
/// distance over the best) is the best share over the second, as the descriptors' chi-square
/// ratio is. No view: `from_view` false. Throws ClassifierError naming the classifier and the
/// crop for NaN, infinite or negative scores, all zero, or not six of them.
Classification classificationFromScores(const std::vector<double>& scores,
                                        const std::string& classifier, const std::string& crop_id);

}  // namespace pipescan::recognition
