#pragma once

#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::sim {

/// Geometric validation of a parsed scene: everything inside the tank, no two objects
/// overlapping, no pipe or support through an object, no two pipes crossing. Throws
/// core::InputError naming the scene file and the line of the offending entry.
void checkScene(const Scene& scene);

}  // namespace pipescan::sim
