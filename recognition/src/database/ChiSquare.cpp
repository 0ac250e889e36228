#include "pipescan/recognition/database/ChiSquare.hpp"

#include <limits>

#include "pipescan/core/Error.hpp"

namespace pipescan::recognition {

double chiSquare(const float* a, const float* b, std::size_t bins) {
  double sum = 0.0;
  for (std::size_t i = 0; i < bins; ++i) {
    const double s = double(a[i]) + double(b[i]);
    if (s > 0.0) {
      const double d = double(a[i]) - double(b[i]);
      sum += d * d / s;
    }
  }
  return sum;
}

double chiSquare(const std::vector<float>& a, const std::vector<float>& b) {
  PIPESCAN_CHECK_EQ(a.size(), b.size());
  return chiSquare(a.data(), b.data(), a.size());
}

double viewDistance(const std::vector<std::vector<float>>& a,
                    const std::vector<std::vector<float>>& b) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& x : a)
    for (const auto& y : b) best = std::min(best, chiSquare(x, y));
  return best;
}

double chiSquareWithin(const float* a, const float* b, std::size_t bins, double bound) {
  constexpr std::size_t kBlock = 32;  // bins between two looks at the bound
  double sum = 0.0;
  for (std::size_t start = 0; start < bins; start += kBlock) {
    const std::size_t end = std::min(bins, start + kBlock);
    for (std::size_t i = start; i < end; ++i) {
      const double s = double(a[i]) + double(b[i]);
      if (s > 0.0) {
        const double d = double(a[i]) - double(b[i]);
        sum += d * d / s;
      }
    }
    if (sum > bound) return std::numeric_limits<double>::infinity();
  }
  return sum;
}

double viewDistanceWithin(const std::vector<std::vector<float>>& a,
                          const std::vector<std::vector<float>>& b, double bound) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& x : a)
    for (const auto& y : b) {
      PIPESCAN_CHECK_EQ(x.size(), y.size());
      // A pair farther than the best pair so far cannot be the minimum either.
      best = std::min(best, chiSquareWithin(x.data(), y.data(), x.size(), std::min(best, bound)));
    }
  return best;
}

}  // namespace pipescan::recognition
