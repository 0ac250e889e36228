// A scan's recognition result as the closed loop reads it back (experiment::readObservations):
// the objects, their poses, each descriptor's class and ranking, and the evaluation's matches.
#include "FuzzTarget.hpp"
#include "pipescan/experiment/ClosedLoop.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pipescan;
  const auto file =
      fuzz::scratchFile("scan-0000.json", {reinterpret_cast<const char*>(data), size});
  using recognition::DescriptorType;
  fuzz::expectInputErrorOrSuccess([&] {
    experiment::readObservations(file, {DescriptorType::kCvfh, DescriptorType::kOurCvfh});
  });
  return 0;
}
