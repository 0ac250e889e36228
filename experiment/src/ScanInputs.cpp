#include "pipescan/experiment/ScanInputs.hpp"

#include "pipescan/core/Error.hpp"
#include "pipescan/core/ScanSidecar.hpp"

namespace pipescan::experiment {

std::vector<recognition::ScanInput> scanInputs(const std::filesystem::path& input) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(input, ec)) {
    std::vector<recognition::ScanInput> scans;
    for (const auto& m : core::readMissionScans(input))
      scans.push_back({m.stem, m.cloud, m.sidecar});
    if (scans.empty())
      throw core::InputError("the mission lists no scans", (input / "manifest.json").string());
    return scans;
  }
  if (!fs::is_regular_file(input, ec))
    throw core::InputError("is neither a PCD file nor a mission folder", input.string());
  return {{input.stem().string(), input, core::sidecarOf(input)}};
}

std::vector<recognition::DescriptorType> pipelineDescriptors(const std::string& name) {
  if (name == "all")
    return {recognition::DescriptorType::kCvfh, recognition::DescriptorType::kOurCvfh};
  return {*recognition::parseDescriptor(name)};
}

}  // namespace pipescan::experiment
