#include <cstdio>
#include <nlohmann/json.hpp>

#include "Cli.hpp"
#include "pipescan/core/Paths.hpp"
#include "pipescan/sim/ScanBenchmark.hpp"

namespace pipescan::tools {
namespace {

struct BenchArgs {
  CommonOptions common;
  std::filesystem::path scene = core::dataDir() / "scenes" / "test-structure.yaml";
  std::filesystem::path models = core::dataDir() / "models";
  int repeats = 9;
  bool json = false;
};

void runBenchScan(const BenchArgs& a) {
  core::ThreadLimit limit(a.common.threads);
  const sim::Scene scene = sim::loadScene(a.scene, a.models);
  const sim::RayScene rays(scene);
  const sim::ScannerProfile profile;
  const sim::Scanner scanner(profile, scene.water, sim::ReconstructionModel::kExact);
  // The default scan: 3 m from the structure's centre, as `pipescan scan` takes it.
  const Eigen::Vector3d target = scene.structureBounds().center();
  const Eigen::Vector3d eye = target + Eigen::Vector3d(0.8, -2.75, 1.0);
  const auto r = sim::benchmarkScan(rays, scanner, sim::lookAtScanner(eye, target), a.repeats);
  if (a.json) {
    std::printf("%s\n", nlohmann::json{{"points", r.points},
                                       {"scan_ms", r.scan_ms},
                                       {"bare_embree_ms", r.bare_embree_ms},
                                       {"ratio", r.ratio},
                                       {"laser_rays", r.laser_rays},
                                       {"occlusion_rays", r.occlusion_rays},
                                       {"threads", a.common.threads == 0 ? core::hardwareThreads()
                                                                         : a.common.threads},
                                       {"repeats", a.repeats}}
                            .dump()
                            .c_str());
    return;
  }
  std::printf("scan of %s from %.2f m, %d repeats (medians), %d threads\n",
              a.scene.string().c_str(), (eye - target).norm(), a.repeats,
              a.common.threads == 0 ? core::hardwareThreads() : a.common.threads);
  std::printf("  %-28s %12zu\n", "points", r.points);
  std::printf("  %-28s %12zu\n", "laser rays", r.laser_rays);
  std::printf("  %-28s %12zu\n", "occlusion rays", r.occlusion_rays);
  std::printf("  %-28s %12.2f ms\n", "scan (full simulation)", r.scan_ms);
  std::printf("  %-28s %12.2f ms\n", "bare Embree, same rays", r.bare_embree_ms);
  std::printf("  %-28s %12.2f\n", "ratio", r.ratio);
  std::printf("  %-28s %12.1f x\n", "faster than the device (2 s)", 2000.0 / r.scan_ms);
}

}  // namespace

void registerBenchCommand(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks with figures to report");
  bench->require_subcommand(1);
  auto a = std::make_shared<BenchArgs>();
  auto* scan =
      bench->add_subcommand("scan", "Time the default scan against bare Embree on the same rays");
  scan->add_option("SCENE", a->scene, "Scene YAML")->capture_default_str();
  scan->add_option("--repeats", a->repeats, "Timed repeats (the median is reported)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  scan->add_flag("--json", a->json, "One JSON object: points, scan_ms, bare_embree_ms, ratio");
  scan->add_option("--models", a->models, "Model catalog folder")->capture_default_str();
  addThreadsOption(scan, a->common);
  scan->callback([a] { runBenchScan(*a); });
}

}  // namespace pipescan::tools
