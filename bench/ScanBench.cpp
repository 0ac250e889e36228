// One simulated scan of the default scene from 3 m (what `pipescan bench scan` reports, here
// under Google Benchmark's statistics). Run:
//   build/release/bench/pipescan_bench --benchmark_filter=Scan --benchmark_repetitions=5

#include <benchmark/benchmark.h>

#include "pipescan/core/Paths.hpp"
#include "pipescan/sim/scanner/Scanner.hpp"

namespace {

void BM_ScanTestStructure(benchmark::State& state) {
  using namespace pipescan;
  const auto data = core::dataDir();
  const sim::Scene scene = sim::loadScene(data / "scenes" / "test-structure.yaml", data / "models");
  const sim::RayScene rays(scene);
  const sim::Scanner scanner({}, scene.water, sim::ReconstructionModel::kExact);
  const Eigen::Vector3d target = scene.structureBounds().center();
  const sim::ConstantMotion still(
      sim::lookAtScanner(target + Eigen::Vector3d(0.8, -2.75, 1.0), target),
      Eigen::Vector3d::Zero(), 0.0);
  std::size_t points = 0;
  for (auto _ : state) {
    const auto scan = scanner.scan(rays, still, Eigen::Isometry3d::Identity(), 0.0, {});
    points = scan.points.size();
    benchmark::DoNotOptimize(points);
  }
  state.counters["points"] = static_cast<double>(points);
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(points), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ScanTestStructure)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
