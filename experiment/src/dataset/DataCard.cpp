// The data card of a crop dataset: what it holds and how it was made, for whoever trains on it.
#include "DatasetConditions.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/Labels.hpp"

namespace pipescan::experiment {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string command(const json& settings) {
  return core::str("pipescan dataset --out DIR --structures ", settings["structures"].get<int>(),
                   " --scans ", settings["scans"].get<int>(), " --first-seed ",
                   settings["first_seed"].get<std::uint64_t>(), " --seed ",
                   settings["seed"].get<std::uint64_t>(),
                   settings["randomise"].get<bool>() ? "" : " --no-randomise", " --points ",
                   settings["points"].get<int>());
}

// The folder's key file without its newline.
std::string datasetKey(const fs::path& out) {
  std::string key = core::readFile(out / "dataset.key");
  while (!key.empty() && (key.back() == '\n' || key.back() == '\r')) key.pop_back();
  return key;
}

}  // namespace

void writeDataCard(const fs::path& out, const json& settings, const std::vector<json>& structures,
                   const CropDatasetResult& result) {
  json per_class = json::object();
  for (unsigned id = 0; id < result.per_class.size(); ++id)
    per_class[id == 0 ? "0 (false detection or impure crop)"
                      : core::str(id, " ", core::labelName(id))] = result.per_class[id];
  const json card = {{"settings", settings},
                     {"key", datasetKey(out)},
                     {"command", command(settings)},
                     {"structures_with_crops", result.structures},
                     {"structures_skipped", result.skipped},
                     {"crops", result.crops},
                     {"crops_per_class", per_class},
                     {"structures", structures}};
  core::writeFileAtomic(out / "card.json", card.dump(1) + "\n");

  std::string md = core::str(
      "# Crop dataset\n\n",
      "The scan pipeline's own crops (Algorithms 1 and 2, the improved segmentation) of simulated ",
      "missions around random structures ", settings["first_seed"].get<std::uint64_t>(), " to ",
      settings["first_seed"].get<std::uint64_t>() + settings["structures"].get<std::uint64_t>() - 1,
      " (far from the benchmark's splits: dev 11 to 31, test from 5001), ",
      settings["scans"].get<int>(), " scans each",
      settings["randomise"].get<bool>()
          ? ", each structure in conditions of its own (scanner profile, water, "
            "noise scale, orbit range, height and tilt: card.json)"
          : ", in the calibration's conditions",
      ".\n\nRemake it: `", command(settings), "`.\n\n",
      "Each crop is labelled with the object the evaluation matched it to when at least ",
      core::fixed(settings["min_purity"].get<double>(), 2),
      " of its points are that object's; else class 0. Files per structure: `crops.f32` ",
      "(float32, crops x ", settings["points"].get<int>(), " x 3, the crop frame of ",
      "docs/learned.md), `crops.csv` (one row per crop), `conditions.json`.\n\n",
      "| class | crops |\n|---|---|\n");
  for (const auto& [name, n] : per_class.items())
    md += core::str("| ", name, " | ", n.get<std::size_t>(), " |\n");
  md +=
      core::str("\n", result.structures, " structures with crops, ", result.skipped,
                " draws skipped (the generator or the mission refused them: card.json says why), ",
                result.crops, " crops.\n");
  core::writeFileAtomic(out / "card.md", md);
}

}  // namespace pipescan::experiment
