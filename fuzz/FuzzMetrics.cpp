// A closed loop's metrics.json as `pipescan merge` reads it (recognition::readSweepCells), then
// every table and figure the merge makes of it.
#include "FuzzTarget.hpp"
#include "pipescan/recognition/sweep/SweepMerge.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pipescan;
  fuzz::scratchFile("cell/metrics.json", {reinterpret_cast<const char*>(data), size});
  fuzz::expectInputErrorOrSuccess([&] {
    const auto cells = recognition::readSweepCells({fuzz::scratchDir() / "cell"});
    recognition::sweepTableCsv(cells);
    recognition::sweepRangeCsv(cells);
    recognition::sweepClassCsv(cells);
    recognition::renderSweepMethods(cells);
    recognition::renderSweepNoise(cells);
    recognition::renderSweepRange(cells);
    recognition::renderSweepClasses(cells);
  });
  return 0;
}
