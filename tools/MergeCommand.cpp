#include <cstdio>
#include <filesystem>

#include "Cli.hpp"
#include "Commands.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/experiment/SweepMerge.hpp"

namespace pipescan::tools {
namespace {

namespace fs = std::filesystem;

struct MergeArgs {
  CommonOptions common;
  std::vector<fs::path> cells;
  fs::path out;
  std::string title = "Sweep";
};

void runMergeCommand(const MergeArgs& a) {
  std::vector<fs::path> dirs;
  // A cell is its folder or its metrics.json (what a workflow's rule lists as its output).
  for (const fs::path& c : a.cells)
    dirs.push_back(c.filename() == "metrics.json" ? c.parent_path() : c);
  const auto cells = experiment::readSweepCells(dirs);
  experiment::SweepMergeConfig config;
  config.title = a.title;
  experiment::writeSweepMerge(cells, a.out, config);
  if (!a.common.quiet)
    std::printf("wrote %s: %zu cells merged (table.csv, report.md, 4 figures)\n",
                a.out.string().c_str(), cells.size());
}

}  // namespace

void registerMergeCommand(CLI::App& app) {
  auto a = std::make_shared<MergeArgs>();
  auto* cmd = app.add_subcommand("merge", commandDescription("merge"));
  cmd->add_option("CELL", a->cells,
                  "closed-loop output folders (or their metrics.json), in any order")
      ->required()
      ->check(inputFileOrFolder());
  cmd->add_option("--out", a->out,
                  "Output folder: table.csv, by-range.csv, by-class.csv, "
                  "report.md and the figures")
      ->required()
      ->check(outputFolder());
  cmd->add_option("--title", a->title, "The report's title")->capture_default_str();
  addQuietOption(cmd, a->common);
  cmd->callback([a] { runMergeCommand(*a); });
}

}  // namespace pipescan::tools
