// `pipescan dataset`: its options, parsed into an experiment::CropDatasetConfig.
#include <cstdio>

#include "Cli.hpp"
#include "Commands.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/experiment/CropDataset.hpp"

namespace pipescan::tools {
namespace {

struct DatasetArgs {
  CommonOptions common;
  experiment::CropDatasetConfig config;
  bool fixed_conditions = false;
};

void runDataset(const DatasetArgs& a) {
  core::ThreadLimit limit(a.common.threads);
  experiment::CropDatasetConfig c = a.config;
  c.seed = a.common.seed;
  c.randomise = !a.fixed_conditions;
  auto progress = makeProgress(a.common, "dataset", 1);
  const experiment::CropDatasetResult r = experiment::buildCropDataset(c, *progress);
  if (a.common.quiet) return;
  std::printf("wrote %s: %zu crops from %d structures (%d skipped, %d reused)\n",
              c.out.string().c_str(), r.crops, r.structures, r.skipped, r.reused);
  for (unsigned id = 0; id < r.per_class.size(); ++id)
    std::printf("  %-16s %zu\n", id == 0 ? "none" : core::labelName(id).c_str(), r.per_class[id]);
}

}  // namespace

void registerDatasetCommand(CLI::App& app) {
  auto a = std::make_shared<DatasetArgs>();
  auto* cmd = app.add_subcommand("dataset", commandDescription("dataset"));
  cmd->add_option("--out", a->config.out, "Dataset folder (a killed run resumes into it)")
      ->required()
      ->check(outputFolder());
  cmd->add_option("--structures", a->config.structures, "Random structures, one orbit each")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--scans", a->config.scans, "Scans of each structure's orbit")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--first-seed", a->config.first_seed,
                  "Structure k is random structure FIRST + k (keep clear of the benchmark's "
                  "seeds)")
      ->capture_default_str();
  cmd->add_option("--points", a->config.input.points, "Points of each crop the network reads")
      ->check(CLI::Range(16, 4096))
      ->capture_default_str();
  cmd->add_option("--min-purity", a->config.min_purity,
                  "Share of a crop's points that must be its object's for its label (else 0)")
      ->check(CLI::Range(0.01, 1.0))
      ->capture_default_str();
  cmd->add_option("--models", a->config.models, "Model catalog folder")
      ->check(inputFolder())
      ->capture_default_str();
  cmd->add_flag("--no-randomise", a->fixed_conditions,
                "Every structure in the calibration's conditions (the paper's scanner, the "
                "tank's water, the random orbit) instead of drawn ones");
  cmd->add_flag("--keep-scans", a->config.keep_scans,
                "Keep each structure's mission folder (its scans and sidecars) beside its crops");
  addSeedOption(cmd, a->common);
  addThreadsOption(cmd, a->common);
  addQuietOption(cmd, a->common);
  cmd->callback([a] { runDataset(*a); });
}

}  // namespace pipescan::tools
