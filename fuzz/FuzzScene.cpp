// The scene reader (sim::parseScene): YAML text -> a validated scene.
#include "FuzzTarget.hpp"
#include "pipescan/core/Paths.hpp"
#include "pipescan/sim/scene/Scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pipescan;
  static sim::ModelLibrary library(core::dataDir() / "models");
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz::expectInputErrorOrSuccess([&] { sim::parseScene(text, "fuzz-scene.yaml", library); });
  return 0;
}
