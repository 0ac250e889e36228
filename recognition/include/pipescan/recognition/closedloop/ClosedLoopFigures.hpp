#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "pipescan/core/Image.hpp"
#include "pipescan/recognition/closedloop/ClosedLoop.hpp"
#include "pipescan/recognition/scoring/TwinScore.hpp"

namespace pipescan::recognition {

/// Figure 13: a method's confusion (percent of each true class's observations) as a heatmap.
core::Image renderScoresHeatmap(const std::string& title, const ClassScores& scores,
                                const std::vector<ObjectClass>& classes);

/// Figure 14: accuracy, recall and precision per class, one bar per method.
core::Image renderClassBars(const std::string& title, const MethodScores& scores,
                            const std::vector<ObjectClass>& classes);

/// Figure 12, seen from above: every observation placed by navigation (left, coloured by its
/// ICNN track) and by the chained IJCBB transforms (right, by its IJCBB track); the true
/// objects as black rings. Positions in the map frame (the first scan's navigation).
core::Image renderObjectMaps(const std::vector<std::vector<Observation>>& scans,
                             const TrackingResult& navigation, const TrackingResult& ijcbb,
                             const std::vector<Eigen::Vector3d>& true_objects_map);

/// Issue 17: the true structure (left) and the rebuilt one laid on the world by the scoring's
/// alignment (right), seen from above and from the side: objects as squares in their class's
/// colour with their port stubs, pipes as lines.
core::Image renderTwin(const StructureTwin& twin, const TrueStructure& truth,
                       const Eigen::Isometry3d& T_world_map,
                       const std::vector<ObjectClass>& classes);

}  // namespace pipescan::recognition
