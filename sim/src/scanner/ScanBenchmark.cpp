#include "pipescan/sim/scanner/ScanBenchmark.hpp"

#include <algorithm>
#include <chrono>
#include <memory>

#include "pipescan/core/Median.hpp"
#include "pipescan/core/Parallel.hpp"
#include "scene/RaySceneImpl.hpp"

namespace pipescan::sim {
namespace {

using core::median;

class FixedPose final : public PoseSource {
 public:
  explicit FixedPose(const Eigen::Isometry3d& T) : T_(T) {}
  Eigen::Isometry3d T_world_body(double) const override { return T_; }

 private:
  Eigen::Isometry3d T_;
};

}  // namespace

ScanBenchmarkResult benchmarkScan(const RayScene& scene, const Scanner& scanner,
                                  const Eigen::Isometry3d& T_world_scanner, int repeats) {
  using Clock = std::chrono::steady_clock;
  const FixedPose pose(T_world_scanner);
  ScanConfig config;
  ScanBenchmarkResult r;
  ScanRays rays;
  const Scan first =
      scanner.scan(scene, pose, Eigen::Isometry3d::Identity(), 0.0, config, nullptr, &rays);
  r.points = first.points.size();
  r.laser_rays = rays.laser_origin.size();
  r.occlusion_rays = rays.occlusion_origin.size();

  // The same rays, line by line as the scanner casts them.
  const RayScene::Impl& impl = scene.impl();
  const std::size_t lines = static_cast<std::size_t>(scanner.profile().lines);
  const std::size_t fan = r.laser_rays / lines;
  const std::size_t occ_per_line = (r.occlusion_rays + lines - 1) / lines;
  // Scans and bare casts take turns, so that a drift of the machine's speed (a virtual
  // machine's neighbours, the clock) weighs on both medians alike.
  std::vector<double> scan_ms, bare_ms;
  for (int i = 0; i < repeats; ++i) {
    auto t0 = Clock::now();
    const Scan s = scanner.scan(scene, pose, Eigen::Isometry3d::Identity(), 0.0, config);
    scan_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    t0 = Clock::now();
    core::parallelFor(lines, [&](std::size_t k) {
      embree::setFlushDenormals();
      embree::BatchHits hits;
      embree::intersectBatch(impl.top, rays.laser_origin.data() + k * fan,
                             rays.laser_direction.data() + k * fan, fan, hits);
      const std::size_t begin = std::min(k * occ_per_line, r.occlusion_rays);
      const std::size_t end = std::min(begin + occ_per_line, r.occlusion_rays);
      // The second bounces' rays (a glossy profile), as many a line.
      const std::size_t bounces = rays.bounce_origin.size(),
                        per_line = (bounces + lines - 1) / lines;
      const std::size_t b0 = std::min(k * per_line, bounces), b1 = std::min(b0 + per_line, bounces);
      if (b1 > b0) {
        embree::BatchHits bounce_hits;
        embree::intersectBatch(impl.top, rays.bounce_origin.data() + b0,
                               rays.bounce_direction.data() + b0, b1 - b0, bounce_hits);
      }
      std::unique_ptr<bool[]> blocked(new bool[end - begin + 1]);
      embree::occludedBatch(
          impl.top, rays.occlusion_origin.data() + begin, rays.occlusion_direction.data() + begin,
          rays.occlusion_length.data() + begin, end - begin, 1e-4f, blocked.get());
    });
    bare_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  ScanConfig timed = config;
  timed.time_stages = true;
  for (int i = 0; i < repeats; ++i)
    r.stages += scanner.scan(scene, pose, Eigen::Isometry3d::Identity(), 0.0, timed).stages;
  r.stages *= 1.0 / repeats;
  r.scan_ms = median(scan_ms);
  r.bare_embree_ms = median(bare_ms);
  r.ratio = r.scan_ms / r.bare_embree_ms;
  return r;
}

}  // namespace pipescan::sim
