#include "pipescan/recognition/estimation/ClassEstimation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipescan/core/Error.hpp"

namespace pipescan::recognition {

std::vector<int> compatibleClasses(core::Connectivity group) {
  switch (group) {
    case core::Connectivity::kThreePipes:
      return {3, 6};  // Algorithm 5, line 6
    case core::Connectivity::kTwoOrthogonal:
      return {2, 3, 6};  // line 7
    case core::Connectivity::kTwoCollinear:
      return {1, 3, 5, 6};  // line 8
    case core::Connectivity::kOneOrNone:
      break;
  }
  return {1, 2, 3, 4, 5, 6};  // line 9
}

std::vector<int> ConnectivityEvidence::compatible(int min_observations, double min_share) const {
  std::vector<int> out = {1, 2, 3, 4, 5, 6};
  const int total = seen[0] + seen[1] + seen[2] + seen[3];
  for (int g = 0; g < 4; ++g) {
    if (seen[g] < min_observations || seen[g] < min_share * total) continue;
    const std::vector<int> allowed = compatibleClasses(static_cast<core::Connectivity>(g));
    std::vector<int> kept;
    std::set_intersection(out.begin(), out.end(), allowed.begin(), allowed.end(),
                          std::back_inserter(kept));
    out = kept;
  }
  PIPESCAN_CHECK(!out.empty());  // every group allows 3 and 6
  return out;
}

void ClassPosterior::update(const ObservationModel::Matrix& P, int z, double weight) {
  PIPESCAN_CHECK(z >= 1 && z <= 6);
  PIPESCAN_CHECK(weight >= 0.0 && weight <= 1.0);
  // Algorithm 4, line 13: P[j] = P(Z_C | X_j) * P(X_j); the normaliser (line 15) is applied
  // when probabilities are read, in logs.
  for (int j = 0; j < 6; ++j) log_p[j] += weight * std::log(P[j][z - 1]);
  ++observations;
}

std::array<double, 6> ClassPosterior::probabilities(const std::vector<int>& classes) const {
  std::array<double, 6> p{};
  double top = -std::numeric_limits<double>::infinity();
  for (int c : classes) top = std::max(top, log_p[c - 1]);
  double sum = 0;
  for (int c : classes) sum += p[c - 1] = std::exp(log_p[c - 1] - top);
  for (double& v : p) v /= sum;  // Algorithm 4, lines 15-17
  return p;
}

int ClassPosterior::mostLikely(const std::vector<int>& classes) const {
  if (observations == 0) return 0;
  int best = 0;
  for (int c : classes)
    if (best == 0 || log_p[c - 1] > log_p[best - 1]) best = c;
  return best;
}

}  // namespace pipescan::recognition
