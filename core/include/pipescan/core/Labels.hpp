#pragma once

#include <string>

namespace pipescan::core {

/// Point labels of the labelled PCD (the contract between sim and recognition): the class ids
/// 1..6 of Table 1, then the scene's other surfaces. 0 means no ground truth.
enum Label : unsigned {
  kLabelNone = 0,
  // 1..6: models::ClassId
  kLabelPipe = 7,
  kLabelSupport = 8,
  kLabelFloor = 9,
  kLabelWall = 10,
};

constexpr unsigned kLabelCount = 11;

/// "Ball-Valve", ..., "pipe", "support", "floor", "wall"; "none" for 0 or unknown.
std::string labelName(unsigned label);

}  // namespace pipescan::core
