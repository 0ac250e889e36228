#pragma once

#include <array>
#include <vector>

#include "pipescan/core/Connectivity.hpp"
#include "pipescan/recognition/estimation/ObservationModel.hpp"

namespace pipescan::recognition {

/// Algorithm 5, lines 5-9: the classes (ids 1..6) compatible with one connectivity group.
std::vector<int> compatibleClasses(core::Connectivity group);

/// What the segmentation has said so far about an object's pipes (the semantic input of
/// Algorithm 5), counted per Table 4 group over its observations.
struct ConnectivityEvidence {
  std::array<int, 4> seen{};  ///< observations per group, indexed by core::Connectivity

  void add(core::Connectivity group) { ++seen[static_cast<int>(group)]; }
  /// The classes compatible with every group seen at least `min_observations` times and in
  /// at least `min_share` of the observations (the intersection: seen with 2 collinear and
  /// with 2 orthogonal pipes means a tee). The intersection of Table 4's sets always holds
  /// R-Tee and 3-Way, so it is never empty. Defaults: any group seen once (Algorithm 5).
  std::vector<int> compatible(int min_observations = 1, double min_share = 0.0) const;
};

/// An object's class posterior over the six classes, in logs (a track seen 100 times would
/// underflow doubles otherwise).
struct ClassPosterior {
  std::array<double, 6> log_p{};  ///< uniform prior: Algorithm 4, line 11
  int observations = 0;

  /// Algorithm 4, lines 12-17: multiplies in P(Z = z | X = j) for every class j (z in 1..6),
  /// read from `P` (ObservationModel::forMargin gives the one for a view's margin).
  /// `weight` in [0, 1] scales the view's log-likelihood (1: Algorithm 4 as written).
  void update(const ObservationModel::Matrix& P, int z, double weight = 1.0);
  /// Normalised probabilities restricted to `classes` (Algorithm 5: the others are 0).
  std::array<double, 6> probabilities(const std::vector<int>& classes) const;
  /// Algorithm 4, line 18: the most likely class among `classes` (ties: the lower id); 0 before
  /// any observation.
  int mostLikely(const std::vector<int>& classes) const;
};

}  // namespace pipescan::recognition
