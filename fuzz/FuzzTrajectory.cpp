// The mission (trajectory, mount, navigation) reader (sim::parseMission), then the trajectory
// and navigation it asks for.
#include "FuzzTarget.hpp"
#include "pipescan/sim/mission/Mission.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pipescan;
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz::expectInputErrorOrSuccess([&] {
    const sim::MissionSpec mission = sim::parseMission(text, "fuzz-mission.yaml");
    (void)mission.scanTimes();
  });
  return 0;
}
