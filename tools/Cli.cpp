#include "Cli.hpp"

namespace pipescan::tools {

void addQuietOption(CLI::App* app, CommonOptions& options) {
  app->add_flag("-q,--quiet", options.quiet, "No progress output on stderr");
}

void addSeedOption(CLI::App* app, CommonOptions& options) {
  app->add_option("--seed", options.seed,
                  "Seed of every random draw: same seed, same bytes, whatever --threads")
      ->capture_default_str();
}

void addThreadsOption(CLI::App* app, CommonOptions& options) {
  app->add_option("--threads", options.threads, "Worker threads (0 = all cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

std::unique_ptr<core::Progress> makeProgress(const CommonOptions& options, std::string label,
                                             std::size_t total) {
  return std::make_unique<core::Progress>(std::move(label), total,
                                          !options.quiet && core::stderrIsTerminal());
}

}  // namespace pipescan::tools
