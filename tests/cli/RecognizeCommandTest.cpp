// `pipescan recognize` end to end on simulated scans and on bad inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <set>

#include "../../recognition/src/scan/PipeSteps.hpp"
#include "../TestUtil.hpp"
#include "../support/FlatDatabase.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/recognition/confusion/Confusion.hpp"
#include "pipescan/recognition/database/Classifier.hpp"
#include "pipescan/recognition/scan/Pipes.hpp"
#include "pipescan/recognition/scan/Planes.hpp"
#include "pipescan/recognition/scan/ScanPipeline.hpp"
#include "pipescan/recognition/scan/Segmentation.hpp"
#include "pipescan/recognition/scan/ViewCrop.hpp"
#include "pipescan/sim/mission/ObjectViews.hpp"

namespace pipescan::test {
namespace {

using recognition::Pipe;
using recognition::Points;
namespace fs = std::filesystem;

// The command end to end on a scan of the test structure, against a level-0 database.
class RecognizeCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const auto scene = (sourceDir() / "scenes/test-structure.yaml").string();
    const auto mission = (sourceDir() / "scenes/test-mission.yaml").string();
    ASSERT_EQ(
        runPipescan("mission " + scene + " --trajectory " + mission +
                    " --scans 2 --seed 2 --quiet --out " + (dir_->path() / "mission").string())
            .exit_code,
        0);
    ASSERT_EQ(
        runPipescan("views --level 0 --quiet --out " + (dir_->path() / "db").string()).exit_code,
        0);
  }
  static void TearDownTestSuite() { delete dir_; }
  static TempDir* dir_;
};
TempDir* RecognizeCommand::dir_ = nullptr;

TEST_F(RecognizeCommand, MissionScansOfTheTestStructureFindTheirPipesAndObjects) {
  const fs::path out = dir_->path() / "out";
  const std::string args = "recognize " + (dir_->path() / "mission").string() + " --db " +
                           (dir_->path() / "db").string() + " --png --out ";
  const auto r = runPipescan(args + out.string() + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto scan = nlohmann::json::parse(readText(out / "scan-0000.json"));
  const auto summary = nlohmann::json::parse(readText(out / "evaluation.json"));
  EXPECT_TRUE(fs::is_regular_file(out / "scan-0001.png"));
  EXPECT_EQ(summary.at("scans").get<int>(), 2);
  // The first scans of the default mission see most of the structure from 3 to 4 m: the floor
  // goes, and most pipes and objects are found near their origins (over the whole mission:
  // pipe recall 0.89, object recall 0.94, median error 20 mm; these two scans against this
  // level-0 database: 0.81, 0.96 and 24 mm; the bounds leave a margin for two scans' worth).
  EXPECT_GE(summary.at("plane_points_removed").get<double>(), 0.98);
  EXPECT_LT(summary.at("object_points_lost_to_planes").get<double>(), 0.02);
  EXPECT_GE(summary.at("pipe_recall").get<double>(), 0.6);
  EXPECT_GE(summary.at("object_recall").get<double>(), 0.75);
  EXPECT_LE(summary.at("median_localisation_error_m").get<double>(), 0.04);
  EXPECT_GE(scan.at("objects").size(), 5u);
  for (const auto& o : scan.at("objects"))
    if (!o.contains("not_described")) {
      EXPECT_TRUE(o.at("recognition").contains("cvfh"));
      EXPECT_EQ(o.at("recognition").at("cvfh").at("ranking").size(), 6u);
    }
  // One thread gives the same bytes; a rerun after removing one scan's result (as a kill
  // before its JSON was renamed would leave it) redoes that scan only, to the same bytes.
  const fs::path one = dir_->path() / "out-1";
  ASSERT_EQ(runPipescan(args + one.string() + " --threads 1").exit_code, 0);
  for (const char* f : {"scan-0000.json", "scan-0001.json", "evaluation.json", "evaluation.md"})
    EXPECT_EQ(readText(one / f), readText(out / f)) << f;
  const std::string before = readText(out / "scan-0001.json");
  fs::remove(out / "scan-0001.json");
  const auto again = runPipescan(args + out.string());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("1 from an earlier run"), std::string::npos) << again.out;
  EXPECT_EQ(readText(out / "scan-0001.json"), before);
}

TEST_F(RecognizeCommand, BadInputsExitTwoNamingTheFileAndWriteNothing) {
  const fs::path bad = dir_->path() / "bad";
  fs::create_directories(bad);
  {  // a PCD without x y z
    std::ofstream f(bad / "noxyz.pcd");
    f << "# .PCD v0.7\nVERSION 0.7\nFIELDS intensity\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 1\nHEIGHT 1\n"
         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n0.5\n";
  }
  {  // a valid PCD of no points
    std::ofstream f(bad / "empty.pcd");
    f << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\n"
         "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n";
  }
  core::LabelledCloud nan(3);
  nan[1].x = std::nanf("");
  core::writePcd(nan, bad / "nan.pcd");
  const std::string db = " --db " + (dir_->path() / "db").string();
  for (const char* name : {"noxyz.pcd", "empty.pcd", "nan.pcd"}) {
    const fs::path out = dir_->path() / (std::string("out-") + name);
    const auto r =
        runPipescan("recognize " + (bad / name).string() + db + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / (fs::path(name).stem().string() + ".json"))) << name;
  }
  // Not a database.
  const auto r = runPipescan("recognize " + (dir_->path() / "mission").string() + " --db " +
                             bad.string() + " --out " + (dir_->path() / "out-nodb").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_->path() / "out-nodb"));
}

}  // namespace
}  // namespace pipescan::test
