#include "pipescan/experiment/ScanInputs.hpp"

#include "pipescan/core/Error.hpp"
#include "pipescan/core/ScanSidecar.hpp"
#include "pipescan/experiment/SimViewRenderer.hpp"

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

void validateViewDatabaseOptions(const ViewDatabaseOptions& o) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw core::InputError(what);
  };
  need(sim::parseViewMode(o.mode).has_value(),
       core::str("mode: '", core::printable(o.mode), "' is not ideal or scanner"));
  need(o.level >= 0 && o.level <= 3, core::str("level must be 0 to 3 (got ", o.level, ")"));
  need(!o.distances_m.empty() && o.distances_m.size() <= 8, "distances: 1 to 8 values");
  for (double d : o.distances_m)
    need(d >= 0.5 && d <= 10, core::str("distances must be 0.5 to 10 m (got ", d, ")"));
  need(o.resolution_m >= 0.001 && o.resolution_m <= 0.05,
       core::str("resolution must be 0.001 to 0.05 m (got ", o.resolution_m, ")"));
}

std::vector<recognition::DescriptorType> pipelineDescriptors(const std::string& name) {
  if (name == "all")
    return {recognition::DescriptorType::kCvfh, recognition::DescriptorType::kOurCvfh};
  return {*recognition::parseDescriptor(name)};
}

}  // namespace pipescan::experiment
