// The view database loader (recognition::loadDatabase). Input: manifest.json, or
// manifest.json, "\n---8<---\n", then views/v.json (a view record the manifest may list).
#include "FuzzTarget.hpp"
#include "pipescan/recognition/database/ViewDatabase.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pipescan;
  auto [manifest, view] = fuzz::splitInput({reinterpret_cast<const char*>(data), size});
  const auto dir = fuzz::scratchDir() / "db";
  fuzz::scratchFile("db/manifest.json", manifest);
  fuzz::scratchFile("db/views/v.json", view);
  fuzz::expectInputErrorOrSuccess([&] { recognition::loadDatabase(dir); });
  return 0;
}
