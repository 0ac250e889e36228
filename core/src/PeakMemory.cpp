#include "pipescan/core/PeakMemory.hpp"

#include <fstream>
#include <limits>
#include <string>

namespace pipescan::core {

double peakMemoryMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return 1024.0 * std::stod(line.substr(6)) / 1e6;  // kB
  return std::numeric_limits<double>::quiet_NaN();
}

bool resetPeakMemory() {
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";
  clear.flush();
  return static_cast<bool>(clear);
}

}  // namespace pipescan::core
