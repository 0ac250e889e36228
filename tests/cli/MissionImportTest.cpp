// A simulated mission exported as a ROS bag and imported back runs through the closed loop as a
// recording would: no ground truth, the same recognition, the same SLAM and map.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../TestUtil.hpp"

namespace pipescan::test {
namespace {

namespace fs = std::filesystem;

// One scan's recognition as the pipeline wrote it, without what names the run or scores it.
std::string recognitionOnly(const fs::path& file) {
  nlohmann::json j = nlohmann::json::parse(readText(file));
  for (const char* key : {"job", "evaluation", "scan"}) j.erase(key);
  return j.dump(1);
}

TEST(MissionImport, ABagRoundTripGivesTheSameRecognitionTrajectoryAndMapWithoutScores) {
  TempDir dir;
  const fs::path scenes = sourceDir() / "scenes", m = dir.path() / "m", bag = dir.path() / "m.bag";
  const fs::path imported = dir.path() / "imported", db = dir.path() / "db";
  ASSERT_EQ(runPipescan("views --level 0 --quiet --out " + db.string()).exit_code, 0);
  ASSERT_EQ(runPipescan("mission " + (scenes / "test-structure.yaml").string() + " --trajectory " +
                        (scenes / "test-mission.yaml").string() + " --scans 4 --quiet --out " +
                        m.string())
                .exit_code,
            0);
  ASSERT_EQ(runPipescan("export rosbag " + m.string() + " --quiet --out " + bag.string()).exit_code,
            0);
  // Two odometry topics (truth and navigation): which one is the vehicle's is the user's call.
  auto r = runPipescan("import rosbag " + bag.string() + " --out " + imported.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/pipescan/odometry/navigation, /pipescan/odometry/true"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(imported));
  r = runPipescan("import rosbag " + bag.string() +
                  " --odometry-topic /pipescan/odometry/navigation --quiet --out " +
                  imported.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const std::string loop =
      " --calibration-structures 1 --calibration-scans 3 --quiet --db " + db.string() + " --out ";
  const fs::path original = dir.path() / "original", recorded = dir.path() / "recorded";
  ASSERT_EQ(runPipescan("closed-loop --mission " + m.string() + loop + original.string()).exit_code,
            0);
  // The navigation noise the SLAM assumes is the simulated mission's: given as the file.
  r = runPipescan("closed-loop --mission " + imported.string() + " --trajectory " +
                  (scenes / "test-mission.yaml").string() + loop + recorded.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int k = 0; k < 4; ++k) {
    const std::string scan = "recognize/scan-000" + std::to_string(k) + ".json";
    EXPECT_EQ(recognitionOnly(original / scan), recognitionOnly(recorded / scan)) << scan;
  }
  for (const char* file : {"trajectory.csv", "slam-objects.csv"})
    EXPECT_EQ(readText(original / file), readText(recorded / file)) << file;

  const auto scored = nlohmann::json::parse(readText(original / "metrics.json"));
  const auto unscored = nlohmann::json::parse(readText(recorded / "metrics.json"));
  EXPECT_FALSE(unscored.at("ground_truth").get<bool>());
  for (const char* key : {"detection", "objects_at_end_right", "trajectory", "objects_at_end"})
    EXPECT_FALSE(unscored.contains(key)) << key;  // nothing scored without truth
  EXPECT_FALSE(unscored.at("structure").at("cvfh").contains("score"));
  EXPECT_TRUE(scored.at("structure").at("cvfh").contains("score"));
  // Every track of the headline association, with its class per descriptor.
  EXPECT_EQ(unscored.at("objects").size(),
            scored.at("tracking").at("slam").at("tracks").get<std::size_t>());
  EXPECT_NE(readText(recorded / "report.md").find("**No ground truth**"), std::string::npos);
  EXPECT_TRUE(fs::exists(recorded / "twin-cvfh.yaml"));

  // The truth association needs what a recording has not.
  r = runPipescan("closed-loop --mission " + imported.string() + " --association truth" + loop +
                  (dir.path() / "truth").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("association"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "truth"));
}

}  // namespace
}  // namespace pipescan::test
