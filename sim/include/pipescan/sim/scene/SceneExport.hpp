#pragma once

#include <filesystem>

#include "pipescan/core/Image.hpp"
#include "pipescan/sim/scene/Render.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::sim {

/// Writes the assembled scene as one .glb: a node per object, pipe and support (and the floor
/// and walls with `with_tank`), coloured by class, extras {label, instance, class}.
void exportSceneGlb(const Scene& scene, const std::filesystem::path& path, bool with_tank = true);

/// A three-quarter view from above that frames the structure.
ViewCamera defaultSceneView(const Scene& scene, double aspect = 4.0 / 3.0);

/// A shaded picture of the scene, objects coloured by class, with a legend.
core::Image renderScene(const Scene& scene, const ViewCamera& camera,
                        const RenderConfig& config = {});

}  // namespace pipescan::sim
