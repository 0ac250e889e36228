#pragma once

#include <optional>
#include <string>

namespace pipescan::core {

/// The connectivity groups of the paper's Table 4 / Algorithm 5: what the simulator's ground
/// truth records and what the segmentation finds, compared by the evaluation.
enum class Connectivity {
  kThreePipes,     ///< 3 pipes: 2 collinear + 1 orthogonal (R-Tee, 3-Way)
  kTwoOrthogonal,  ///< 2 orthogonal pipes (Elbow, or a tee seen with 2)
  kTwoCollinear,   ///< 2 collinear pipes (all but Elbow and R-Socket)
  kOneOrNone,      ///< 1 or 0 pipes: any class
};

/// "3 pipes (2 collinear + 1 orthogonal)", "2 orthogonal pipes", "2 collinear pipes",
/// "1 or no pipe" (the sidecars' `group`).
const char* connectivityName(Connectivity c);

/// The group named `name` (connectivityName's words), or nothing.
std::optional<Connectivity> parseConnectivity(const std::string& name);

/// Algorithm 5, lines 6-9: the group of an object with `pipes` connected pipes, `collinear`
/// when two of them are collinear.
Connectivity connectivityGroup(int pipes, bool collinear);

}  // namespace pipescan::core
