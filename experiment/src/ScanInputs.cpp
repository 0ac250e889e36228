#include "pipescan/experiment/ScanInputs.hpp"

#include <algorithm>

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

namespace {

std::vector<std::string> listItems(const std::string& list) {
  std::vector<std::string> items;
  std::size_t from = 0;
  for (std::size_t comma; (comma = list.find(',', from)) != std::string::npos; from = comma + 1)
    items.push_back(list.substr(from, comma - from));
  items.push_back(list.substr(from));
  return items;
}

}  // namespace

std::vector<recognition::DescriptorType> pipelineDescriptors(const std::string& list) {
  std::vector<recognition::DescriptorType> out;
  auto add = [&](recognition::DescriptorType t) {
    if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
  };
  for (const std::string& item : listItems(list)) {
    if (item == "all") {
      add(recognition::DescriptorType::kCvfh);
      add(recognition::DescriptorType::kOurCvfh);
    } else if (item != recognition::kCropNetworkName) {
      if (const auto t = recognition::parseDescriptor(item)) add(*t);
    }
  }
  return out;
}

std::string descriptorListProblem(const std::string& list, bool need_geometric) {
  bool geometric = false;
  std::vector<std::string> seen;
  for (const std::string& item : listItems(list)) {
    const auto t = recognition::parseDescriptor(item);
    const bool matched = t == recognition::DescriptorType::kCvfh ||
                         t == recognition::DescriptorType::kOurCvfh || item == "all";
    if (!matched && item != recognition::kCropNetworkName)
      return core::str("descriptor '", core::printable(item),
                       "' is not cvfh, ourcvfh, pointnet or all");
    if (std::find(seen.begin(), seen.end(), item) != seen.end())
      return core::str("descriptor '", item, "' is listed twice");
    seen.push_back(item);
    geometric = geometric || matched;
  }
  if (need_geometric && !geometric)
    return core::str("descriptor '", core::printable(list),
                     "': a closed loop needs cvfh or ourcvfh beside pointnet (the database's "
                     "views give the poses' first guess and the rebuilt structure)");
  return {};
}

std::vector<recognition::CropClassifier> descriptorClassifiers(
    const std::string& list, const std::filesystem::path& network_file) {
  const auto items = listItems(list);
  if (std::find(items.begin(), items.end(), recognition::kCropNetworkName) == items.end())
    return {};
  const auto network = recognition::CropNetwork::load(
      network_file.empty() ? recognition::defaultCropNetworkFile() : network_file);
  return {recognition::networkClassifier(network)};
}

}  // namespace pipescan::experiment
