// pipescan: git-style subcommands over the sim and recognition libraries. Each subcommand
// parses and validates its input, then calls a library; no algorithm lives here.

#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <new>

#include "Cli.hpp"
#include "Commands.hpp"
#include "CommandsLoader.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Version.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "pipescan: synthetic underwater laser scans of pipe structures, and the "
      "recognition stack that runs on them"};
  app.name("pipescan");
  app.set_version_flag("--version", std::string("pipescan ") + pipescan::core::version());
  app.require_subcommand(1);
  app.fallthrough(false);
  pipescan::tools::registerModelsCommand(app);
  pipescan::tools::registerSceneCommand(app);
  // The subcommands that need PCL come from a module loaded only when one of them runs.
  bool module_command = false;
  for (const auto& c : pipescan::tools::kCommands)
    module_command =
        module_command || (c.in_module && argc > 1 && std::strcmp(argv[1], c.name) == 0);
  if (module_command) {
    try {
      pipescan::tools::registerModuleCommands(app);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pipescan: error: %s\n", e.what());
      return 1;
    }
  } else {
    pipescan::tools::registerModuleCommandNames(app);
  }
  pipescan::tools::hardenOptions(app);

  // CLI11 would only say "a subcommand is required": name the word it did not know.
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const auto* sub : app.get_subcommands([](CLI::App*) { return true; }))
      known = known || sub->get_name() == argv[1];
    if (!known) {
      std::fprintf(stderr, "pipescan: unknown subcommand '%s' (see 'pipescan --help')\n",
                   pipescan::core::printable(argv[1]).c_str());
      return 2;
    }
  }
  // Every failure ends as one line: 2 for what the user gave, 1 for the environment (a disk, a
  // permission, a library that failed), with the path where one is known.
  using pipescan::core::printable;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::fprintf(stderr, "pipescan: %s (see 'pipescan --help')\n", printable(e.what()).c_str());
    return 2;
  } catch (const pipescan::core::InputError& e) {
    std::fprintf(stderr, "pipescan: %s\n", e.what());
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "pipescan: error: %s: %s\n", printable(e.path1().string()).c_str(),
                 printable(e.code().message()).c_str());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "pipescan: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pipescan: error: %s\n", printable(e.what()).c_str());
    return 1;
  }
  return 0;
}
