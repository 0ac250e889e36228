#pragma once

// A closed loop over a mission without ground truth (a recording imported from a bag): what it
// estimated, written without a single score.

#include <nlohmann/json.hpp>
#include <string>

#include "pipescan/experiment/ClosedLoop.hpp"

namespace pipescan::experiment {

/// The database's name of class `id` ("class 7" for one it has not).
std::string className(const ClosedLoopJob& job, int id);

/// metrics.json: the run, its tracks with their classes per descriptor, the SLAM's correction
/// of the navigation, the observation models and the rebuilt structure (`structure`).
nlohmann::json unscoredMetricsJson(const ClosedLoopJob& job, const ClosedLoopResult& r,
                                   const nlohmann::json& structure);
/// report.md's part before the rebuilt structure: says there is no truth, then the same.
std::string unscoredReport(const ClosedLoopJob& job, const ClosedLoopResult& r);

}  // namespace pipescan::experiment
