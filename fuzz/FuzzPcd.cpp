// The labelled PCD reader (core::readPcd), the input of recognition from real scans.
#include "FuzzTarget.hpp"
#include "pipescan/core/LabelledCloud.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pipescan;
  const auto file = fuzz::scratchFile("cloud.pcd", {reinterpret_cast<const char*>(data), size});
  fuzz::expectInputErrorOrSuccess([&] { core::readPcd(file); });
  return 0;
}
