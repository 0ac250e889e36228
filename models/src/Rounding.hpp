#pragma once

#include <cmath>

namespace pipescan::models {

// Micrometre rounding keeps files readable (0.084, not 0.08400000259); + 0.0 turns -0 into 0.
inline double roundMicro(double v) {
  return std::round(v * 1e6) / 1e6 + 0.0;
}

}  // namespace pipescan::models
