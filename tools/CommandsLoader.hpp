#pragma once

#include <CLI/CLI.hpp>

namespace pipescan::tools {

/// Loads libpipescan-commands.so (beside the executable in a build tree, in
/// <prefix>/<libdir>/pipescan once installed, or $PIPESCAN_COMMANDS_MODULE) and registers its
/// subcommands on `app`. Throws std::runtime_error with the file and the loader's reason when
/// it cannot (an installation problem: exit 1).
void registerModuleCommands(CLI::App& app);

/// Registers each module subcommand by name and description only, for `pipescan --help`.
void registerModuleCommandNames(CLI::App& app);

}  // namespace pipescan::tools
