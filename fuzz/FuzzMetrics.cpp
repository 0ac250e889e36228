// A closed loop's metrics.json as `pipescan merge` reads it (experiment::readSweepCells), then
// every table and figure the merge makes of it.
#include "FuzzTarget.hpp"
#include "pipescan/experiment/SweepMerge.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pipescan;
  fuzz::scratchFile("cell/metrics.json", {reinterpret_cast<const char*>(data), size});
  fuzz::expectInputErrorOrSuccess([&] {
    const auto cells = experiment::readSweepCells({fuzz::scratchDir() / "cell"});
    experiment::sweepTableCsv(cells);
    experiment::sweepRangeCsv(cells);
    experiment::sweepClassCsv(cells);
    experiment::renderSweepMethods(cells);
    experiment::renderSweepNoise(cells);
    experiment::renderSweepRange(cells);
    experiment::renderSweepClasses(cells);
  });
  return 0;
}
