#pragma once

// The simulator's scene as recognition's scoring sees it: the one place the ground truth
// crosses from sim to the recognition types.

#include <filesystem>
#include <string>

#include "pipescan/recognition/scoring/TwinScore.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::experiment {

/// The objects (instance, class, pose, ports) and the pipes between ports of `scene`.
recognition::TrueStructure trueStructure(const sim::Scene& scene);

/// A hash of the structure alone (each object's class and pose to the millimetre, the pipe
/// count), whatever the file's order, names, tank or water: what a calibration refuses to share
/// with the structure it scores.
std::string structureHash(const sim::Scene& scene);

/// "" when `file` is a valid scene for the catalog in `models_dir`, else why, with the file
/// named by its file name only (metrics.json must not depend on where the folder is).
std::string sceneProblem(const std::filesystem::path& file,
                         const std::filesystem::path& models_dir);

}  // namespace pipescan::experiment
