#pragma once

#include <cstddef>
#include <vector>

namespace pipescan::recognition {

/// The chi-square histogram distance the paper matches descriptors with (§2.5):
///   chi2(a, b) = sum_i (a_i - b_i)^2 / (a_i + b_i), bins where both are zero skipped.
/// No 1/2 factor (like FLANN's ChiSquareDistance). Histograms must be non-negative.
double chiSquare(const float* a, const float* b, std::size_t bins);
double chiSquare(const std::vector<float>& a, const std::vector<float>& b);

/// A view is described by several histograms (one per smooth cluster for CVFH): the distance
/// between two views is the smallest distance over all descriptor pairs (many-to-many).
double viewDistance(const std::vector<std::vector<float>>& a,
                    const std::vector<std::vector<float>>& b);

/// chiSquare when it is at most `bound`, else infinity: the sum's terms are non-negative, so
/// once a partial sum exceeds the bound the whole does too and the rest is not added. Equal
/// to chiSquare bit for bit wherever it returns a finite value (the same terms in the same
/// order).
double chiSquareWithin(const float* a, const float* b, std::size_t bins, double bound);

/// viewDistance when it is at most `bound`, else infinity (chiSquareWithin per pair).
double viewDistanceWithin(const std::vector<std::vector<float>>& a,
                          const std::vector<std::vector<float>>& b, double bound);

}  // namespace pipescan::recognition
