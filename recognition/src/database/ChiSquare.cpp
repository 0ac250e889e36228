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

}  // namespace pipescan::recognition
