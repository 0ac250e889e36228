#include "pipescan/recognition/scan/Pipes.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/sample_consensus/sac_model_circle.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>
#include <utility>

#include "../PclCloud.hpp"
#include "PipeSteps.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/core/Parallel.hpp"

namespace pipescan::recognition {
namespace {

using namespace pipes;

using pclcloud::Cloud;
using pclcloud::Normals;

struct Axis {
  Eigen::Vector3f point;
  Eigen::Vector3f direction;  // unit
  float radius;
};

// One run of a RANSAC cylinder's inliers: its axis and extent along it.
struct Run {
  Axis axis;
  float t0, t1;
};

// The voxel copy with normals, NaN normals dropped (they would poison RANSAC's normal test).
void voxelCopy(const Points& points, const std::vector<std::size_t>& candidates,
               const PipeConfig& config, Cloud::Ptr& cloud, Normals::Ptr& normals) {
  Points chosen;
  chosen.reserve(candidates.size());
  for (std::size_t i : candidates) chosen.push_back(points[i]);
  const auto voxels = pclcloud::voxelGrid(pclcloud::toPcl(chosen), config.ransac.voxel_m);
  const Normals estimated = pclcloud::normalsOf(voxels, config.ransac.normal_radius_m);
  cloud = std::make_shared<Cloud>();
  normals = std::make_shared<Normals>();
  for (std::size_t i = 0; i < voxels->size(); ++i) {
    if (!pclcloud::finiteNormal(estimated[i])) continue;
    cloud->push_back((*voxels)[i]);
    normals->push_back(estimated[i]);
  }
}

// Algorithm 1, line 4 (DetectPipes): RANSAC rounds on the voxel copy; each round's inliers are
// split into connected runs along the axis (gaps longer than run_gap_m separate two pipes on
// one line, e.g. both sides of a valve).
void ransacRunsIn(Cloud::Ptr cloud, Normals::Ptr normals, const PipeConfig& config,
                  std::vector<Run>& runs) {
  pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> sac;
  sac.setModelType(pcl::SACMODEL_CYLINDER);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setNormalDistanceWeight(config.ransac.normal_weight);
  sac.setDistanceThreshold(config.ransac.distance_threshold_m);
  sac.setMaxIterations(config.ransac.max_iterations);
  sac.setRadiusLimits(config.radius_m - config.ransac.radius_tolerance_m,
                      config.radius_m + config.ransac.radius_tolerance_m);
  sac.setOptimizeCoefficients(true);
  const std::size_t min_inliers =
      static_cast<std::size_t>(std::max(config.ransac.chunk_min_inliers, 3));
  for (int round = 0; round < config.ransac.max_pipes && cloud->size() >= min_inliers; ++round) {
    // A cylinder's second sample drawn near its first: two points of one pipe, not of two
    // surfaces across the scan (most random pairs would give radii outside the limits).
    // Unsorted: the second sample is drawn at random among the neighbours, so their order by
    // distance is not needed, and sorting them was a third of RANSAC's time.
    auto tree = std::make_shared<pclcloud::SerialKdTree>(false);
    tree->setInputCloud(cloud);
    sac.setSamplesMaxDist(config.ransac.sample_distance_m, tree);
    sac.setInputCloud(cloud);
    sac.setInputNormals(normals);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients model;
    sac.segment(inliers, model);
    if (model.values.size() != 7 || inliers.indices.size() < min_inliers) break;
    Axis axis{{model.values[0], model.values[1], model.values[2]},
              {model.values[3], model.values[4], model.values[5]},
              std::abs(model.values[6])};  // the refined radius may come out negative
    const float norm = axis.direction.norm();
    const bool usable = axis.point.allFinite() && axis.direction.allFinite() && norm > 0 &&
                        std::abs(axis.radius - config.radius_m) <= config.ransac.fit_tolerance_m;
    if (usable) {
      axis.direction /= norm;
      std::vector<float> t;
      t.reserve(inliers.indices.size());
      for (int i : inliers.indices)
        t.push_back(axis.direction.dot((*cloud)[i].getVector3fMap() - axis.point));
      std::sort(t.begin(), t.end());
      std::size_t begin = 0;
      for (std::size_t k = 1; k <= t.size(); ++k) {
        if (k < t.size() && t[k] - t[k - 1] <= config.ransac.run_gap_m) continue;
        const std::size_t count = k - begin;
        // A run cut by the chunk's edge is short: lengths are judged after merging.
        if (count * 2 >= min_inliers) runs.push_back({axis, t[begin], t[k - 1]});
        begin = k;
      }
    }
    // The round's inliers leave the copy whether or not they made a pipe, so that the next
    // round looks elsewhere.
    pclcloud::removeIndices(cloud, normals, inliers.indices);
  }
}

// Algorithm 1, line 4 over the whole copy: RANSAC chunk by chunk (cubes of chunk_m). In a
// chunk a pipe holds a large share of the points, so RANSAC's adaptive count ends after tens
// of iterations instead of running to its limit over the whole scan, and a short pipe is not
// outvoted by long ones. A pipe crossing chunks gives one run per chunk, which Algorithm 1
// merges. The copy is cut by chunk_passes grids, grid k shifted by k / chunk_passes of a
// chunk along each axis: a short pipe cut by one grid's chunk faces, or whose points a
// fitting's failed round took away (a round's inliers leave its chunk either way), lies
// whole in a chunk of another, and Algorithm 1 merges what two grids both find.
std::vector<Run> ransacRuns(const Cloud::Ptr& cloud, const Normals::Ptr& normals,
                            const PipeConfig& config) {
  std::vector<Run> runs;
  if (cloud->empty()) return runs;
  Eigen::Vector3f lo = (*cloud)[0].getVector3fMap();
  for (const auto& p : *cloud) lo = lo.cwiseMin(p.getVector3fMap());
  const auto size = static_cast<float>(config.ransac.chunk_m);
  const int passes = std::max(config.ransac.chunk_passes, 1);
  std::map<std::array<int, 4>, std::vector<std::size_t>> chunks;  // ordered: same bytes
  for (int k = 0; k < passes; ++k) {
    const float shift = size * static_cast<float>(k) / static_cast<float>(passes);
    const Eigen::Vector3f origin = lo - Eigen::Vector3f::Constant(shift);
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      const Eigen::Vector3f c = ((*cloud)[i].getVector3fMap() - origin) / size;  // >= 0
      chunks[{k, static_cast<int>(c.x()), static_cast<int>(c.y()), static_cast<int>(c.z())}]
          .push_back(i);
    }
  }
  // The chunks are independent (PCL's RANSAC draws from a fixed seed per call), so they run
  // side by side and their runs are joined in the chunks' order: the same runs on any threads.
  std::vector<const std::vector<std::size_t>*> busy;
  for (const auto& [key, members] : chunks)
    if (members.size() >= static_cast<std::size_t>(config.ransac.chunk_min_inliers))
      busy.push_back(&members);
  std::vector<std::vector<Run>> per_chunk(busy.size());
  core::parallelFor(busy.size(), [&](std::size_t c) {
    auto part = std::make_shared<Cloud>();
    auto part_normals = std::make_shared<Normals>();
    for (std::size_t i : *busy[c]) {
      part->push_back((*cloud)[i]);
      part_normals->push_back((*normals)[i]);
    }
    ransacRunsIn(part, part_normals, config, per_chunk[c]);
  });
  for (auto& r : per_chunk) runs.insert(runs.end(), r.begin(), r.end());
  return runs;
}

}  // namespace

float axisDistance(const Pipe& pipe, const Eigen::Vector3f& p) {
  const Eigen::Vector3f d = p - pipe.point;
  return (d - pipe.direction.dot(d) * pipe.direction).norm();
}

namespace pipes {

std::vector<Pipe> mergePipes(std::vector<Pipe> detections, const Points& points,
                             const PipeConfig& config) {
  std::vector<Pipe> out;
  std::vector<char> used(detections.size(), 0);
  for (std::size_t i = 0; i < detections.size(); ++i) {  // line 5
    if (used[i]) continue;
    // Line 6: the duplicates of P_i, grown until no further detection is collinear and
    // overlapping with one of them.
    std::vector<std::size_t> group = {i};
    used[i] = 1;
    for (std::size_t g = 0; g < group.size(); ++g)
      for (std::size_t j = 0; j < detections.size(); ++j)
        if (!used[j] && duplicates(detections[group[g]], detections[j], config)) {
          used[j] = 1;
          group.push_back(j);
        }
    // Line 7 (MergePipes): the axis of the best supported detection, the union of the inliers,
    // the extent of the union along that axis.
    const std::size_t best = *std::max_element(group.begin(), group.end(), [&](auto a, auto b) {
      return detections[a].inliers.size() < detections[b].inliers.size();
    });
    Pipe merged = detections[best];
    for (std::size_t g : group)
      if (g != best)
        merged.inliers.insert(merged.inliers.end(), detections[g].inliers.begin(),
                              detections[g].inliers.end());
    std::sort(merged.inliers.begin(), merged.inliers.end());
    merged.inliers.erase(std::unique(merged.inliers.begin(), merged.inliers.end()),
                         merged.inliers.end());
    setExtent(merged, points);
    out.push_back(std::move(merged));  // line 8; line 9 is `used`
  }
  return out;
}

}  // namespace pipes

PipeResult detectPipes(const Points& points, const std::vector<std::size_t>& candidates,
                       const PipeConfig& config) {
  core::quietPclConsole();  // RANSAC prints a line for each degenerate sample
  PIPESCAN_CHECK_GT(config.ransac.voxel_m, 0.0);
  PIPESCAN_CHECK_GT(config.ransac.normal_radius_m, 0.0);
  PIPESCAN_CHECK_GT(config.radius_m, config.ransac.radius_tolerance_m);
  PipeResult out;
  Cloud::Ptr cloud;
  Normals::Ptr normals;
  voxelCopy(points, candidates, config, cloud, normals);
  const std::vector<Run> runs = ransacRuns(cloud, normals, config);

  // Every candidate point goes to the run whose surface it lies nearest, within the band and
  // the run's extent (half a gap beyond each end).
  // The band is asymmetric about the known radius: the fittings' sockets are 6.5 mm proud of
  // the pipe (38.5 against 32 mm), the R-Socket's spigot 7 mm inside it.
  const auto inner = static_cast<float>(config.point_band_inner_m);
  const auto outer = static_cast<float>(config.point_band_outer_m);
  const auto radius = static_cast<float>(config.radius_m);
  const float reach = 0.0f;
  std::vector<int> owner(candidates.size(), -1);
  // Blocks of points side by side; within a point the runs are tried in order, so a tie goes
  // to the first run whatever the threads.
  core::parallelForRanges(candidates.size(), 4096, [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      float residual = std::numeric_limits<float>::infinity();
      const Eigen::Vector3f& p = points[candidates[k]];
      for (std::size_t r = 0; r < runs.size(); ++r) {
        const Axis& a = runs[r].axis;
        const Eigen::Vector3f d = p - a.point;
        const float t = a.direction.dot(d);
        if (t < runs[r].t0 - reach || t > runs[r].t1 + reach) continue;
        const float signed_e = (d - t * a.direction).norm() - radius;
        if (signed_e < -inner || signed_e > outer) continue;
        const float e = std::abs(signed_e);
        if (e < residual) {
          residual = e;
          owner[k] = static_cast<int>(r);
        }
      }
    }
  });
  std::vector<Pipe> pipes(runs.size());
  for (std::size_t k = 0; k < candidates.size(); ++k)
    if (owner[k] >= 0) pipes[owner[k]].inliers.push_back(candidates[k]);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    Pipe& p = pipes[r];
    if (p.inliers.empty()) continue;
    p.point = runs[r].axis.point;
    p.direction = runs[r].axis.direction;
    p.radius = runs[r].axis.radius;
    setExtent(p, points);
    out.detections.push_back(std::move(p));
  }
  // A pipe is judged whole: after merging, cut at fittings, each piece on its own axis, long
  // enough and with enough points.
  for (Pipe& merged : mergePipes(out.detections, points, config)) {
    for (Pipe& p : splitAtFittings(merged, points, config)) {
      refitAxis(p, points, config);
      if (p.length() >= config.min_length_m &&
          p.inliers.size() >= static_cast<std::size_t>(config.min_points) &&
          !fittingPiece(p, points, config))
        out.pipes.push_back(std::move(p));
    }
  }
  // Pipes hidden in part are one again before their interior is judged.
  bridgeGaps(out.pipes, points, candidates, config);
  // The interior first: its margin is measured from the ends RANSAC found, which stop short
  // of the sockets; the extension then walks up to them.
  absorbInterior(out.pipes, points, candidates, config);
  extendToFittings(out.pipes, points, candidates, config);
  return out;
}

}  // namespace pipescan::recognition
