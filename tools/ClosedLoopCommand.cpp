// `pipescan closed-loop`: its options, parsed into an experiment::ClosedLoopExperiment.
#include <cstdio>

#include "Cli.hpp"
#include "Commands.hpp"
#include "DescriptorOptions.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/experiment/ClosedLoopExperiment.hpp"
#include "pipescan/experiment/CommandClassifier.hpp"
#include "pipescan/experiment/ScanInputs.hpp"

namespace pipescan::tools {
namespace {

struct ClosedLoopArgs {
  CommonOptions common;
  ScannerOptions scanner;
  experiment::ClosedLoopExperiment experiment;
  std::filesystem::path times;  ///< a CSV of each stage's wall-clock seconds, apart from the data
  std::vector<std::string> classifier_commands;  ///< NAME=CMD each
  double classifier_timeout_s = 30;
  std::filesystem::path network;  ///< --network: pointnet's weights; empty: the shipped ones
};

experiment::ClosedLoopExperiment experimentOf(const ClosedLoopArgs& a) {
  experiment::ClosedLoopExperiment e = a.experiment;
  e.scanner.profile = a.scanner.profile;
  e.scanner.reconstruction = a.scanner.reconstruction;
  e.scanner.noise_scale = a.scanner.noise_scale;
  e.seed = a.common.seed;
  e.threads = a.common.threads;
  e.classifiers = experiment::descriptorClassifiers(e.descriptor, a.network);
  for (auto& c : experiment::commandClassifiers(a.classifier_commands, a.classifier_timeout_s))
    e.classifiers.push_back(std::move(c));
  return e;
}

void runClosedLoopCommand(const ClosedLoopArgs& a) {
  const experiment::ClosedLoopExperiment e = experimentOf(a);
  auto progress = makeProgress(a.common, "closed-loop", 1);
  StageTimes times;
  const auto result = experiment::runClosedLoopExperiment(e, *progress, &times);
  if (!a.times.empty()) {
    std::string csv = "stage,seconds\n";
    for (const auto& [stage, seconds] : times)
      csv += core::str("\"", stage, "\",", seconds, "\n");  // stage names hold commas
    core::writeFileAtomic(a.times, csv);
  }
  if (!a.common.quiet) std::fputs(experiment::closedLoopSummary(e, result).c_str(), stdout);
}

// What the calibration measures on, shared by closed-loop and calibrate.
void addCalibrationOptions(CLI::App* cmd, experiment::ClosedLoopExperiment& e) {
  cmd->add_option("--calibration-structures", e.improved.calibration_structures,
                  "improved: random structures whose crops give P(Z|X)")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  cmd->add_option("--calibration-scans", e.improved.calibration_scans,
                  "improved: scans of the orbit around each")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--calibration-seed", e.improved.calibration_seed,
                  "improved: the calibration structures are random structures 1000 * this + 1, "
                  "+ 2, ... (0: --seed)")
      ->capture_default_str();
}

void addEnvironmentOptions(CLI::App* cmd, ClosedLoopArgs& a) {
  cmd->add_option("--models", a.experiment.models, "Model catalog folder")
      ->check(inputFolder())
      ->capture_default_str();
  cmd->add_option("--water", a.experiment.water,
                  "A YAML file with a water: mapping (the scene format's keys) replacing the "
                  "scene's water and the calibration structures'")
      ->check(inputFile());
  addScannerOptions(cmd, a.scanner);
  addDeskewOption(cmd, a.experiment.scanner.deskew);
  cmd->add_option("--classifier-cmd", a.classifier_commands,
                  "NAME=COMMAND: also classify every crop with this program, calibrated and "
                  "scored beside the descriptors (docs/your-data.md: it reads a PCD path per "
                  "line, answers a JSON list of six scores per line); repeatable");
  cmd->add_option("--classifier-timeout", a.classifier_timeout_s,
                  "Seconds a --classifier-cmd may take for one crop before it is stopped")
      ->check(CLI::Range(0.001, 3600.0))
      ->capture_default_str();
}

void registerCalibrateCommand(CLI::App& app) {
  auto a = std::make_shared<ClosedLoopArgs>();
  auto& e = a->experiment;
  auto* cmd = app.add_subcommand("calibrate", commandDescription("calibrate"));
  cmd->add_option("--out", e.out, "Output folder (a killed run resumes into it)")
      ->required()
      ->check(outputFolder());
  cmd->add_option("--db", e.db,
                  "View database (default: the improved set-up's, built into the output folder)")
      ->check(inputFolder());
  addDescriptorOptions(cmd, e.descriptor, a->network, true);
  addCalibrationOptions(cmd, e);
  addEnvironmentOptions(cmd, *a);
  addSeedOption(cmd, a->common);
  addThreadsOption(cmd, a->common);
  addQuietOption(cmd, a->common);
  cmd->callback([a] {
    const experiment::ClosedLoopExperiment e = experimentOf(*a);
    auto progress = makeProgress(a->common, "calibrate", 1);
    experiment::runCalibration(e, *progress);
  });
}

}  // namespace

StageTimes timeDefaultClosedLoop(const std::filesystem::path& out, int threads,
                                 const std::filesystem::path& db,
                                 const std::filesystem::path& calibration) {
  experiment::ClosedLoopExperiment e;
  e.out = out;
  e.threads = threads;
  e.db = db;
  e.calibration = calibration;
  StageTimes times;
  experiment::runClosedLoopExperiment(e, core::Progress::silent(), &times);
  return times;
}

void registerClosedLoopCommand(CLI::App& app) {
  auto a = std::make_shared<ClosedLoopArgs>();
  auto& e = a->experiment;
  auto* cmd = app.add_subcommand("closed-loop", commandDescription("closed-loop"));
  cmd->add_option("SCENE", e.scene, "Scene YAML (default: the test structure and the test mission)")
      ->check(inputFile());
  cmd->add_option("--trajectory", e.trajectory,
                  "Mission YAML (default with a SCENE: scenes/random-orbit.yaml, an orbit "
                  "around the tank's axis, where random structures stand)")
      ->check(inputFile());
  cmd->add_option("--mission", e.mission,
                  "Run this mission folder (`pipescan mission`'s, or `pipescan import rosbag`'s, "
                  "which has no ground truth and is not scored) instead of simulating one; "
                  "SCENE then only scores the rebuilt structure, --trajectory the navigation "
                  "noise the SLAM assumes")
      ->check(inputFolder());
  cmd->add_option("--out", e.out, "Output folder (a killed run resumes into it)")
      ->required()
      ->check(outputFolder());
  cmd->add_option("--db", e.db, "View database (default: built into the output folder)")
      ->check(inputFolder());
  cmd->add_option("--confusion", e.confusion,
                  "Folder with `pipescan confusion`'s observation-<d>.json (the SYN P(Z|X)); "
                  "default with --setup paper: computed into the output folder")
      ->check(inputFolder());
  addDescriptorOptions(cmd, e.descriptor, a->network, true);
  cmd->add_option("--association", e.association,
                  "What feeds the estimation: ijcbb, icnn (dead reckoning), truth (labels) or "
                  "slam (IJCBB against the pose graph's map)")
      ->check(CLI::IsMember({"ijcbb", "icnn", "truth", "slam"}))
      ->capture_default_str();
  cmd->add_option(
         "--setup", e.setup,
         "paper: ideal database and the SYN P(Z|X); improved: scanner views cut like crops, "
         "P(Z|X) measured on crops of random structures, unrecognisable views left out")
      ->check(CLI::IsMember({"paper", "improved"}))
      ->capture_default_str();
  addCalibrationOptions(cmd, e);
  cmd->add_option("--calibration", e.calibration,
                  "improved: a `pipescan calibrate` folder whose P(Z|X) to use (measured with "
                  "the same --db, never on the structure scored); default: measured into the "
                  "output folder")
      ->check(inputFolder());
  cmd->add_option("--scans", e.max_scans, "Only the mission's first N scans (default: all)")
      ->check(CLI::Range(1, 1000000));
  addEnvironmentOptions(cmd, *a);
  cmd->add_flag("--png", e.png, "Also a picture per scan like the paper's Figure 6");
  cmd->add_option("--times", a->times,
                  "Also write each stage's wall-clock seconds to this CSV (kept out of the "
                  "output folder, whose bytes do not depend on the machine)")
      ->check(outputFile());
  cmd->add_option("--twin", e.twin,
                  "Also write the rebuilt structure (first descriptor's) to this scene YAML "
                  "(always in the output folder as twin-<descriptor>.yaml)")
      ->check(outputFile());
  addSeedOption(cmd, a->common);
  addThreadsOption(cmd, a->common);
  addQuietOption(cmd, a->common);
  cmd->callback([a] { runClosedLoopCommand(*a); });
}

void registerCalibrationCommands(CLI::App& app) {
  registerClosedLoopCommand(app);
  registerCalibrateCommand(app);
}

}  // namespace pipescan::tools
