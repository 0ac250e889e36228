#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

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
  for (const char* sub :
       {"models", "models generate", "models check", "scene", "scene check", "scene random",
        "scene export", "scene render", "scan", "mission", "recognize", "bench", "bench scan",
        "bench mission", "bench recognition"}) {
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

TEST(Cli, MergeOfAFolderThatIsNoCellNamesItsMetrics) {
  TempDir dir;
  const auto r =
      runPipescan("merge " + dir.path().string() + " --out " + (dir.path() / "merged").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find((dir.path() / "metrics.json").string()), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "merged"));
}

TEST(Cli, ClosedLoopRefusesAnUnknownDeskewAndANegativeNoiseScale) {
  for (const char* bad : {"--deskew sideways", "--noise-scale -1"}) {
    const auto r = runPipescan(std::string("closed-loop --out x ") + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos)
        << r.err;
  }
}

TEST(Cli, ExportRosbagOfAFolderThatIsNoMissionNamesItsManifest) {
  TempDir dir;
  const auto bag = dir.path() / "m.bag";
  const auto r = runPipescan("export rosbag " + dir.path().string() + " --out " + bag.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("manifest.json"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(bag));
  EXPECT_EQ(runPipescan("export").exit_code, 2);  // a subcommand is required
}

TEST(Cli, InvalidSceneGivesFileLineReasonAndExit2) {
  TempDir dir;
  const auto scene = dir.path() / "bad.yaml";
  std::ofstream(scene) << "objects:\n  - {id: a, model: gate-valve, position: [0, 0, 1]}\n";
  const auto r = runPipescan("scene check " + scene.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("bad.yaml:2: unknown model 'gate-valve'"), std::string::npos) << r.err;
}

TEST(Cli, SceneRandomIsReproducibleAndRenderWritesPng) {
  TempDir dir;
  const auto a = dir.path() / "a.yaml", b = dir.path() / "b.yaml", png = dir.path() / "a.png";
  ASSERT_EQ(runPipescan("scene random --seed 11 --out " + a.string()).exit_code, 0);
  ASSERT_EQ(runPipescan("scene random --seed 11 --out " + b.string()).exit_code, 0);
  EXPECT_EQ(readText(a), readText(b));
  const auto r =
      runPipescan("scene render " + a.string() + " --width 160 --height 120 --out " + png.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  const auto c = runPipescan("scene check " + a.string());
  EXPECT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.out.find("objects:    10"), std::string::npos) << c.out;
}

}  // namespace
// The benchmarks' JSON carries each job's peak memory, and the pipeline's a profile beside
// the paper's scanner with their ratio: figures a reader can compare, within sane bounds.
TEST(Cli, BenchReportsPeakMemoryAndTheProfileRatio) {
  const auto scan = runPipescan("bench scan --repeats 1 --json");
  ASSERT_EQ(scan.exit_code, 0) << scan.err;
  const auto s = nlohmann::json::parse(scan.out);
  EXPECT_GT(s.at("peak_rss_mb").get<double>(), 10.0);
  EXPECT_LT(s.at("peak_rss_mb").get<double>(), 2000.0);
  EXPECT_GT(s.at("ratio").get<double>(), 1.0);  // the scan casts the bare run's rays and more
  const auto pipeline = runPipescan("bench pipeline --scans 1 --profile realistic --json");
  ASSERT_EQ(pipeline.exit_code, 0) << pipeline.err;
  const auto p = nlohmann::json::parse(pipeline.out);
  EXPECT_GT(p.at("peak_rss_mb").get<double>(), 10.0);
  EXPECT_LT(p.at("peak_rss_mb").get<double>(), 2000.0);
  EXPECT_NE(p.at("profile").at("name").get<std::string>().find("realistic"), std::string::npos);
  const double ratio = p.at("profile_ratio").get<double>();
  EXPECT_NEAR(ratio,
              p.at("profile").at("parallel_s_per_scan").get<double>() /
                  p.at("parallel_s_per_scan").get<double>(),
              1e-9);
  EXPECT_GT(p.at("profile").at("points_per_scan").get<double>(), 1000.0);
}

}  // namespace pipescan::test
