#pragma once
// Internal to the experiment library: the closed loop's last stage as the experiment sets it up.
#include <filesystem>

#include "pipescan/experiment/ClosedLoopExperiment.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::experiment {

/// The job of runClosedLoop() for this run, all but its set-ups and its recognition folder: the
/// mission's scans, the report's title and settings, the models for poses, the true structure.
ClosedLoopJob closedLoopJob(const ClosedLoopExperiment& experiment, const sim::Scene& scene,
                            const std::filesystem::path& scene_file,
                            const std::filesystem::path& trajectory_file,
                            const recognition::ViewDatabase& db);

}  // namespace pipescan::experiment
