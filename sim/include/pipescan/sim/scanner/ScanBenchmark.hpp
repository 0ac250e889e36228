#pragma once

#include <cstddef>

#include "pipescan/sim/scanner/Scanner.hpp"

namespace pipescan::sim {

struct ScanBenchmarkResult {
  std::size_t points = 0;          ///< points of one scan
  std::size_t laser_rays = 0;      ///< fan rays of one scan
  std::size_t occlusion_rays = 0;  ///< visibility rays of one scan
  double scan_ms = 0;              ///< median wall time of a whole simulated scan
  double bare_embree_ms = 0;       ///< median time of the same rays with bare Embree packets
  double ratio = 0;                ///< scan_ms / bare_embree_ms
  ScanStages stages;               ///< where a scan's thread time goes (mean of `repeats`)
};

/// Times `repeats` scans of `scene` from `T_world_scanner` (noise on, exact reconstruction),
/// each followed by a cast of the same laser and occlusion rays with bare 16-wide Embree calls,
/// parallel over lines like the scanner: no refraction, projection or peak logic (taking
/// turns, a drift of the machine's speed weighs on both medians alike). Then `repeats` more scans
/// timed stage by stage (apart, so that the clock reads do not weigh on scan_ms).
ScanBenchmarkResult benchmarkScan(const RayScene& scene, const Scanner& scanner,
                                  const Eigen::Isometry3d& T_world_scanner, int repeats);

}  // namespace pipescan::sim
