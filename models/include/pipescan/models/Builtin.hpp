#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/models/Model.hpp"
#include "pipescan/models/Primitives.hpp"

namespace pipescan::models {

/// One of the paper's six objects (Table 1).
struct BuiltinInfo {
  int class_id;
  const char* slug;
  const char* name;
  Eigen::Vector3d table1_size_mm;  ///< as printed in Table 1 (its own axis order)
};

/// The six objects in class-id order.
const std::vector<BuiltinInfo>& builtinModels();
std::optional<BuiltinInfo> findBuiltin(const std::string& slug);
std::optional<BuiltinInfo> findBuiltin(int class_id);

/// Builds the parametric CAD of a built-in object (see models/README.md for the axes).
Model buildBuiltin(int class_id, double max_chord_error_m = kDefaultChordErrorM);

/// A straight pipe of the given length and outer diameter along +x from the origin, capped.
TriangleMesh pipeMesh(double length_m, double diameter_m = kPipeDiameterM,
                      double max_chord_error_m = kDefaultChordErrorM);

}  // namespace pipescan::models
