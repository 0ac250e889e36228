#include "CommandsLoader.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "Commands.hpp"
#include "pipescan/core/Error.hpp"

namespace pipescan::tools {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> moduleCandidates() {
  if (const char* file = std::getenv("PIPESCAN_COMMANDS_MODULE")) return {fs::path(file)};
  std::error_code ec;
  const fs::path exe_dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
  return {exe_dir / kModuleFile,
          exe_dir.parent_path() / PIPESCAN_INSTALL_LIBDIR / "pipescan" / kModuleFile};
}

}  // namespace

void registerModuleCommands(CLI::App& app) {
  std::string reasons;
  for (const fs::path& file : moduleCandidates()) {
    std::error_code ec;
    if (!fs::exists(file, ec)) {
      reasons += core::str(reasons.empty() ? "" : "; ", file.string(), ": not found");
      continue;
    }
    // Never closed: the subcommands' callbacks live in it until the process ends.
    void* module = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!module) {
      reasons += core::str(reasons.empty() ? "" : "; ", ::dlerror());
      continue;
    }
    auto entry = reinterpret_cast<RegisterModuleCommands>(::dlsym(module, kModuleEntryPoint));
    if (!entry)
      throw std::runtime_error(core::str(file.string(), ": not a pipescan commands module (no ",
                                         kModuleEntryPoint, ")"));
    entry(&app);
    return;
  }
  throw std::runtime_error(core::str("cannot load the commands module (", reasons,
                                     "); reinstall pipescan or set PIPESCAN_COMMANDS_MODULE"));
}

void registerModuleCommandNames(CLI::App& app) {
  for (const CommandInfo& c : kCommands)
    if (c.in_module) app.add_subcommand(c.name, c.description);
}

}  // namespace pipescan::tools
