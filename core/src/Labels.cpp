#include "pipescan/core/Labels.hpp"

namespace pipescan::core {

std::string labelName(unsigned label) {
  static const char* names[kLabelCount] = {
      "none", "Ball-Valve", "Elbow", "R-Tee", "R-Socket", "Butterfly-Valve", "3-Way-Ball-Valve",
      "pipe", "support",    "floor", "wall"};
  return label < kLabelCount ? names[label] : "none";
}

}  // namespace pipescan::core
