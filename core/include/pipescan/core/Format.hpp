#pragma once

#include <cstdio>
#include <string>

namespace pipescan::core {

/// `v` with `decimals` digits after the point ("%.*f"), whatever its size.
inline std::string fixed(double v, int decimals) {
  const int n = std::snprintf(nullptr, 0, "%.*f", decimals, v);
  std::string out(n > 0 ? static_cast<std::size_t>(n) : 0, '\0');
  std::snprintf(out.data(), out.size() + 1, "%.*f", decimals, v);
  return out;
}

}  // namespace pipescan::core
