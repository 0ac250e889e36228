// Start-up of the command (issue: < 50 ms): wall time of a whole `pipescan` process, from spawn
// to exit, for what needs no PCL (--version, --help, scene check) and for a subcommand that
// loads libpipescan-commands.so (scan --help). Target: < 50 ms (medians, 2 cores).
// Run: build/release/bench/pipescan_bench --benchmark_filter=Startup
// --benchmark_repetitions=15 --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>
#include <vector>

extern char** environ;

namespace {

// Runs the command with stdout and stderr to /dev/null; returns its exit status.
int run(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  int status = -1;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) == 0)
    waitpid(pid, &status, 0);
  posix_spawn_file_actions_destroy(&actions);
  return status;
}

void startup(benchmark::State& state, std::vector<std::string> args) {
  args.insert(args.begin(), PIPESCAN_EXE);
  for (auto _ : state)
    if (run(args) != 0) state.SkipWithError("the command failed");
}

const std::string kScene = std::string(PIPESCAN_SOURCE_DIR) + "/scenes/test-structure.yaml";

BENCHMARK_CAPTURE(startup, Version, {"--version"})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(startup, Help, {"--help"})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(startup, SceneCheck, {"scene", "check", kScene})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(startup, ModuleScanHelp, {"scan", "--help"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
