// `pipescan benchmark`: its options, parsed into an experiment::BenchmarkOptions.
#include <cstdio>

#include "Cli.hpp"
#include "Commands.hpp"
#include "DescriptorOptions.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/experiment/Benchmark.hpp"

namespace pipescan::tools {

void registerBenchmarkCommand(CLI::App& app) {
  auto o = std::make_shared<experiment::BenchmarkOptions>();
  auto common = std::make_shared<CommonOptions>();
  auto* cmd = app.add_subcommand("benchmark", commandDescription("benchmark"));
  cmd->add_option("--split", o->split,
                  "dev (choose settings here), test (report only) or a split file of one's own")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            if (v == "dev" || v == "test") return "";
            if (std::filesystem::path(v).extension() == ".yaml" &&
                std::filesystem::is_regular_file(v))
              return "";
            return "'" + core::printable(v) + "' is not dev, test or a split file (.yaml)";
          },
          "dev|test|FILE.yaml"));
  cmd->add_option("--track", o->track, "clear, realistic, survey or all")
      ->check(CLI::IsMember({"clear", "realistic", "survey", "all"}))
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Output folder (a killed run resumes into it)")
      ->required()
      ->check(outputFolder());
  cmd->add_option("--structures", o->structures, "Only the split's first N structures (0: all)")
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--scans", o->scans, "Only each mission's first N scans (0: all)")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--executor", o->executor, "local or slurm (workflow/profiles)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  cmd->add_option("--cores", o->cores, "local: cores the cells share")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  cmd->add_option("--calibration-structures", o->calibration_structures,
                  "Per track: random structures whose crops give P(Z|X)")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  cmd->add_option("--calibration-scans", o->calibration_scans, "Per track: scans of each")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--classifier-cmd", o->classifier_commands,
                  "NAME=COMMAND: a classifier of crops beside the descriptors in every cell, as "
                  "closed-loop's (docs/your-data.md); repeatable");
  cmd->add_option("--classifier-timeout", o->classifier_timeout_s,
                  "Seconds a --classifier-cmd may take for one crop")
      ->check(CLI::Range(0.001, 3600.0))
      ->capture_default_str();
  addDescriptorOptions(cmd, o->descriptor, o->network, true);
  addSeedOption(cmd, *common);
  addQuietOption(cmd, *common);
  cmd->callback([o, common] {
    experiment::BenchmarkOptions options = *o;
    options.seed = common->seed;
    options.quiet = common->quiet;
    std::error_code ec;
    options.pipescan = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) throw std::runtime_error("/proc/self/exe: cannot find the pipescan command");
    auto progress = makeProgress(*common, "benchmark", 1);
    const auto r = experiment::runBenchmark(options, *progress);
    if (!common->quiet)
      std::printf("benchmark: %zu cells, %d failed; %s/report.md\n", r.cells.size(), r.failed,
                  options.out.string().c_str());
    if (r.failed > 0)
      throw std::runtime_error(std::to_string(r.failed) +
                               " cells failed (their logs' last lines: report.md)");
  });
}

}  // namespace pipescan::tools
