// The scanner profile reader (sim::loadProfile), then the scanner built from it (its
// calibration runs on every profile the reader accepts).
#include "FuzzTarget.hpp"
#include "pipescan/sim/scanner/Scanner.hpp"
#include "pipescan/sim/scanner/ScannerProfile.hpp"
#include "pipescan/sim/scene/Scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pipescan;
  const auto file = fuzz::scratchFile("profile.yaml", {reinterpret_cast<const char*>(data), size});
  fuzz::expectInputErrorOrSuccess([&] {
    const sim::ScannerProfile profile = sim::loadProfile(file);
    const sim::Scanner scanner(profile, sim::Water{}, sim::ReconstructionModel::kExact);
  });
  return 0;
}
