#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "pipescan/core/Image.hpp"
#include "pipescan/experiment/ClosedLoop.hpp"
#include "pipescan/recognition/scoring/TwinScore.hpp"

namespace pipescan::experiment {

/// Figure 13: a method's confusion (percent of each true class's observations) as a heatmap.
core::Image renderScoresHeatmap(const std::string& title, const recognition::ClassScores& scores,
                                const std::vector<recognition::ObjectClass>& classes);

/// Figure 14: accuracy, recall and precision per class, one bar per method.
core::Image renderClassBars(const std::string& title, const MethodScores& scores,
                            const std::vector<recognition::ObjectClass>& classes);

/// Figure 12, seen from above: every observation placed by navigation (left, coloured by its
/// ICNN track) and by the chained IJCBB transforms (right, by its IJCBB track); the true
/// objects as black rings. Positions in the map frame (the first scan's navigation).
/// The paper's Figure 12 with the trajectories added: a top view of the map frame with the true
/// scanner positions, dead reckoning, IJCBB's chained placement and the SLAM's, the true objects
/// and the SLAM's map. No alignment: the map frame is the first scan's navigation frame.
struct TrajectoryLine {
  std::string name;
  std::vector<Eigen::Vector3d> positions;
};
core::Image renderTrajectories(const std::vector<TrajectoryLine>& lines,
                               const std::vector<Eigen::Vector3d>& true_objects,
                               const std::vector<Eigen::Vector3d>& mapped_objects);

core::Image renderObjectMaps(const std::vector<std::vector<recognition::Observation>>& scans,
                             const recognition::TrackingResult& navigation,
                             const recognition::TrackingResult& ijcbb,
                             const std::vector<Eigen::Vector3d>& true_objects_map);

/// The true structure (left) and the rebuilt one laid on the world by the scoring's
/// alignment (right), seen from above and from the side: objects as squares in their class's
/// colour with their port stubs, pipes as lines.
core::Image renderTwin(const recognition::StructureTwin& twin,
                       const recognition::TrueStructure& truth,
                       const Eigen::Isometry3d& T_world_map,
                       const std::vector<recognition::ObjectClass>& classes);

}  // namespace pipescan::experiment
