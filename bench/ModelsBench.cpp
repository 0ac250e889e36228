// Build time of the parametric CAD and of a model preview.
// Run: build/release/bench/pipescan_bench --benchmark_repetitions=5
// --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>

#include "pipescan/models/Builtin.hpp"
#include "pipescan/sim/scene/Render.hpp"

namespace {

void BM_BuildSixModels(benchmark::State& state) {
  for (auto _ : state)
    for (const auto& info : pipescan::models::builtinModels())
      benchmark::DoNotOptimize(pipescan::models::buildBuiltin(info.class_id));
}
BENCHMARK(BM_BuildSixModels)->Unit(benchmark::kMillisecond);

void BM_ModelPreview(benchmark::State& state) {
  const auto model = pipescan::models::buildBuiltin(pipescan::models::kThreeWayBallValve);
  for (auto _ : state) benchmark::DoNotOptimize(pipescan::sim::renderModelPreview(model));
}
BENCHMARK(BM_ModelPreview)->Unit(benchmark::kMillisecond);

}  // namespace
