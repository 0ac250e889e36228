// An observation model file, P(Z|X) with its optional margin bands
// (recognition::loadObservationModel), as `pipescan closed-loop --confusion DIR` reads it.
#include "FuzzTarget.hpp"
#include "pipescan/recognition/estimation/ObservationModel.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pipescan;
  const auto file =
      fuzz::scratchFile("observation-cvfh.json", {reinterpret_cast<const char*>(data), size});
  fuzz::expectInputErrorOrSuccess([&] { recognition::loadObservationModel(file); });
  return 0;
}
