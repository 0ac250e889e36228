#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace pipescan::core {

/// The median as a statistic: the middle value, the mean of the middle two for an even count;
/// 0 for no values. Every median pipescan reports (metrics.json, reports, benchmarks) is this
/// one.
inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// The element of rank n / 2 (the upper of the middle two for an even count), found in linear
/// time: the robust estimates inside the algorithms (a slice's surface, a spread), where the
/// value must be one the sample holds. `v` must not be empty.
template <class T>
T upperMedian(std::vector<T> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace pipescan::core
