// libpipescan-commands.so: the subcommands that need PCL, registered on the command's app once
// it has loaded this module (Commands.hpp says why they are apart).

#include "Cli.hpp"
#include "Commands.hpp"
#include "pipescan/core/LabelledCloud.hpp"

extern "C" __attribute__((visibility("default"))) void pipescan_register_module_commands(
    CLI::App* app) {
  using namespace pipescan::tools;
  pipescan::core::quietPclConsole();
  registerScanCommand(*app);
  registerMissionCommand(*app);
  registerViewsCommand(*app);
  registerDatasetCommand(*app);
  registerConfusionCommand(*app);
  registerRecognizeCommand(*app);
  registerCalibrationCommands(*app);
  registerBenchmarkCommand(*app);
  registerMergeCommand(*app);
  registerExportCommand(*app);
  registerImportCommand(*app);
  registerBenchCommand(*app);
}
