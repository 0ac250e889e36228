#include <gtest/gtest.h>

#include "../TestUtil.hpp"
#include "pipescan/core/Version.hpp"

namespace pipescan::test {
namespace {

int lineCount(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(Cli, HelpListsSubcommandsAndExitsZero) {
  const auto r = runPipescan("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("models"), std::string::npos) << r.out;
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* sub : {"models", "models generate", "models check"}) {
    const auto r = runPipescan(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub << ": " << r.out;
  }
}

TEST(Cli, VersionPrintsProjectVersion) {
  const auto r = runPipescan("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find(core::version()), std::string::npos) << r.out;
}

TEST(Cli, UnknownSubcommandIsUsageErrorOnOneLine) {
  const auto r = runPipescan("frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("frobnicate"), std::string::npos) << r.err;
}

TEST(Cli, NoSubcommandIsUsageError) {
  EXPECT_EQ(runPipescan("").exit_code, 2);
}

TEST(Cli, BadOptionValueIsUsageError) {
  const auto r = runPipescan("models generate --out x --threads -3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--threads"), std::string::npos) << r.err;
}

TEST(Cli, MissingInputFileNamesTheFile) {
  const auto r = runPipescan("models check /nonexistent/valve.stl");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/valve.stl"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pipescan::test
