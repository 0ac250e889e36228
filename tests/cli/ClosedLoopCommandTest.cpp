// `pipescan closed-loop` end to end: ten scans with any thread count, a killed run resumed,
// bad inputs, and a noiseless mission whose rebuilt structure matches the true one.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "../TestUtil.hpp"

extern char** environ;
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/experiment/ClosedLoop.hpp"
#include "pipescan/recognition/estimation/ClassEstimation.hpp"
#include "pipescan/recognition/estimation/ObjectEstimation.hpp"
#include "pipescan/recognition/scoring/ClosedLoopScore.hpp"
#include "pipescan/recognition/tracking/Ijcbb.hpp"
#include "pipescan/recognition/tracking/ObjectTracking.hpp"

namespace pipescan {
namespace {

namespace fs = std::filesystem;
using test::readText;
using test::runPipescan;
using test::TempDir;

// `pipescan closed-loop` end to end on the default mission's first 10 scans, against a
// level-0 database, P(Z|X) measured on 3 scans of one random structure.
class ClosedLoopCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    ASSERT_EQ(
        runPipescan("views --level 0 --quiet --out " + (dir_->path() / "db").string()).exit_code,
        0);
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string args(const fs::path& out) {
    return "closed-loop --scans 10 --calibration-structures 1 --calibration-scans 3 --db " +
           (dir_->path() / "db").string() + " --out " + out.string();
  }
  static TempDir* dir_;
};
TempDir* ClosedLoopCommand::dir_ = nullptr;

TEST_F(ClosedLoopCommand, TenScansAreTrackedEstimatedAndScoredTheSameWithAnyThreadCount) {
  const fs::path out = dir_->path() / "out";
  const auto r = runPipescan(args(out) + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = nlohmann::json::parse(readText(out / "metrics.json"));
  EXPECT_EQ(m.at("scans").get<int>(), 10);
  // Ten scans of the 13-object test structure from 3 to 4 m: about 11 true objects found in
  // each (the whole mission: 11.6), under 20 % false detections (the mission: 11.6 %).
  EXPECT_GE(m.at("observations").get<int>(), 80);
  EXPECT_LT(m.at("false_detections").get<double>(), 0.2 * m.at("observations").get<double>());
  // IJCBB pairs the consecutive scans' objects (the mission: 99.8 % right, 97 % of those to
  // make made); the pairings to make are checked against observations.csv below.
  const auto& ij = m.at("tracking").at("ijcbb");
  EXPECT_GE(ij.at("pairing_precision").get<double>(), 0.98);
  EXPECT_GE(ij.at("pairing_recall").get<double>(), 0.85);
  // Every set-up and method scores every observation once: each row of counts plus the views
  // given no class is that class's observations; the classes of false detections add up to
  // at most their number. (Whether fusion helps is measured on whole missions, in the report:
  // ten scans and a 3-scan P(Z|X) are too few to say.)
  const auto& setups = m.at("setups");
  ASSERT_EQ(setups.size(), 4u);
  EXPECT_EQ(m.at("headline_setup").get<std::string>(), setups.back().at("name").get<std::string>());
  // The headline reads each kept view's P(Z|X) from its margin band: 1.05 to 1.2, 1.2 on.
  const auto& bands =
      setups.back().at("descriptors").at("cvfh").at("observation_model").at("bands");
  ASSERT_EQ(bands.size(), 2u);
  // The first band starts where the estimation stops rejecting views (else a kept view would
  // have no P(Z|X)), the bands ascend, and the bands hold P(Z, B | X): each true class's
  // cells over both bands together are a distribution.
  EXPECT_EQ(bands[0].at("min_margin").get<double>(), setups.back().at("min_margin").get<double>());
  EXPECT_GT(bands[1].at("min_margin").get<double>(), bands[0].at("min_margin").get<double>());
  for (std::size_t i = 0; i < 6; ++i) {
    double sum = 0;
    for (const auto& band : bands)
      for (const auto& p : band.at("P").at(i)) sum += p.get<double>();
    EXPECT_NEAR(sum, 1.0, 1e-9) << "class " << i + 1;
  }
  EXPECT_FALSE(
      setups.front().at("descriptors").at("cvfh").at("observation_model").contains("bands"));
  for (const auto& setup : setups)
    for (const char* d : {"cvfh", "ourcvfh"})
      for (const char* method : {"descriptor", "bayesian", "semantic"}) {
        const auto& c = setup.at("descriptors").at(d).at(method);
        int total = 0, false_given = 0;
        for (int i = 0; i < 6; ++i) {
          total += c.at("unrecognised")[i].get<int>();
          false_given += c.at("false_detections_given")[i].get<int>();
          for (int j = 0; j < 6; ++j) total += c.at("counts")[i][j].get<int>();
        }
        EXPECT_EQ(total, m.at("observations").get<int>()) << d << " " << method;
        EXPECT_LE(false_given, m.at("false_detections").get<int>());
        // Table 5's measure from the counts: the mean over the classes present of each row's
        // diagonal over the row (views given no class included).
        double recall_sum = 0;
        int present = 0;
        for (int i = 0; i < 6; ++i) {
          int row = c.at("unrecognised")[i].get<int>();
          for (int j = 0; j < 6; ++j) row += c.at("counts")[i][j].get<int>();
          if (row == 0) continue;
          ++present;
          recall_sum += 100.0 * c.at("counts")[i][i].get<int>() / row;
        }
        ASSERT_GT(present, 0);
        EXPECT_NEAR(c.at("average_recognition_percent").get<double>(), recall_sum / present, 1e-9)
            << d << " " << method;
      }
  for (const char* f : {"report.md", "map.png", "bars-cvfh.png", "heatmap-cvfh-semantic.png",
                        "heatmap-ourcvfh-model.png", "calibration/observation-crops-cvfh.json",
                        "calibration/observation-crops-bands-ourcvfh.json"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  // observations.csv: a row per observation and false detection, and its headline semantic
  // column gives the headline set-up's CVFH counts.
  std::istringstream csv(readText(out / "observations.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(line.rfind("scan,candidate,track,instance,class_id,group,range_m,prepared_points,"
                       "cvfh_descriptor,cvfh_margin,cvfh_used,cvfh_bayesian,cvfh_semantic,",
                       0),
            0u)
      << line;
  int rows = 0, false_rows = 0;
  std::array<std::array<int, 6>, 6> semantic{};
  std::map<int, std::vector<std::string>> instances;  // per scan index: its true objects' ids
  while (std::getline(csv, line)) {
    ++rows;
    // The group is quoted and holds commas: split the fields before and after it.
    const std::size_t q0 = line.find('"'), q1 = line.find('"', q0 + 1);
    ASSERT_NE(q1, std::string::npos) << line;
    std::vector<std::string> head, tail;
    std::string field;
    for (std::istringstream in(line.substr(0, q0)); std::getline(in, field, ',');)
      head.push_back(field);
    for (std::istringstream in(line.substr(q1 + 2)); std::getline(in, field, ',');)
      tail.push_back(field);
    ASSERT_EQ(head.size(), 5u) << line;
    ASSERT_EQ(tail.size(), 12u) << line;
    const int truth = std::stoi(head[4]), given = std::stoi(tail[6]);
    if (truth > 0) instances[std::stoi(head[0].substr(head[0].rfind('-') + 1))].push_back(head[3]);
    if (truth == 0) ++false_rows;
    if (truth > 0 && given > 0) ++semantic[truth - 1][given - 1];
  }
  EXPECT_EQ(rows, m.at("observations").get<int>() + m.at("false_detections").get<int>());
  EXPECT_EQ(false_rows, m.at("false_detections").get<int>());
  // The pairings to make: observations of one object in consecutive scans. Every association
  // is scored against them, and the labels' oracle makes exactly those.
  int possible = 0;
  for (const auto& [k, here] : instances)
    if (instances.count(k - 1))
      for (const auto& a : here)
        possible +=
            static_cast<int>(std::count(instances[k - 1].begin(), instances[k - 1].end(), a));
  EXPECT_GT(possible, 0);
  for (const char* association : {"ijcbb", "icnn", "truth", "slam"})
    EXPECT_EQ(m.at("tracking").at(association).at("pairings_possible").get<int>(), possible)
        << association;
  EXPECT_EQ(m.at("tracking").at("truth").at("pairings_correct").get<int>(), possible);
  const auto& counts = setups.back().at("descriptors").at("cvfh").at("semantic").at("counts");
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) EXPECT_EQ(semantic[i][j], counts[i][j].get<int>()) << i << j;
  // One thread: the same bytes.
  const fs::path one = dir_->path() / "out-1";
  ASSERT_EQ(runPipescan(args(one) + " --threads 1 --quiet").exit_code, 0);
  for (const char* f : {"metrics.json", "observations.csv", "report.md", "map.png",
                        "bars-ourcvfh.png", "trajectory.csv", "trajectory.png", "slam-objects.csv"})
    EXPECT_EQ(readText(one / f), readText(out / f)) << f;
  // The trajectories: navigation's, IJCBB's chained and the SLAM's, each scan's 1-sigma
  // positive after the anchoring first scan.
  for (const char* placement : {"dead_reckoning", "ijcbb", "slam"})
    EXPECT_GE(m.at("trajectory").at(placement).at("ate_rmse_m").get<double>(), 0) << placement;
  std::istringstream trajectory(readText(out / "trajectory.csv"));
  std::string row;
  std::getline(trajectory, row);
  EXPECT_EQ(row, "scan,t,x,y,z,roll,pitch,yaw,sigma_x,sigma_y,sigma_z");
  int scans = 0;
  while (std::getline(trajectory, row)) {
    const double sigma_x =
        std::stod(row.substr(row.rfind(',', row.rfind(',', row.rfind(',') - 1) - 1) + 1));
    if (scans++ == 0)
      EXPECT_EQ(sigma_x, 0.0) << row;
    else
      EXPECT_GT(sigma_x, 0.0) << row;
  }
  EXPECT_EQ(scans, m.at("scans").get<int>());
}

TEST_F(ClosedLoopCommand, KilledRunResumesToTheSameBytes) {
  // SIGKILL once the scan pipeline has finished a few scans, rerun, compare with a whole run.
  const fs::path out = dir_->path() / "killed";
  const std::string exec_cmd = "exec " + std::string(PIPESCAN_EXE) + " " + args(out) + " --quiet";
  const char* argv[] = {"/bin/sh", "-c", exec_cmd.c_str(), nullptr};
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(out / "recognize" / "scan-0003.json") &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it was killed";
  ASSERT_FALSE(fs::exists(out / "metrics.json"));
  const auto r = runPipescan(args(out) + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path whole = dir_->path() / "whole";
  ASSERT_EQ(runPipescan(args(whole) + " --quiet").exit_code, 0);
  for (const char* f :
       {"metrics.json", "observations.csv", "report.md", "map.png", "trajectory.csv",
        "slam-objects.csv", "calibration/observation-crops-cvfh.json"})
    EXPECT_EQ(readText(out / f), readText(whole / f)) << f;
}

TEST_F(ClosedLoopCommand, BadInputsExitTwoNamingTheFileAndWriteNothing) {
  const fs::path out = dir_->path() / "bad";
  auto r = runPipescan("closed-loop /no/such/scene.yaml --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/no/such/scene.yaml"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  const fs::path confusion = dir_->path() / "bad-confusion";
  fs::create_directories(confusion);
  core::writeFileAtomic(confusion / "observation-cvfh.json", "{\"P\": 3}");
  r = runPipescan("closed-loop --descriptor cvfh --confusion " + confusion.string() + " --out " +
                  out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("observation-cvfh.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // A structure the calibration would be measured on (random structure 1001 for seed 1; the
  // same structure in other water) is refused before anything is written.
  const fs::path copy = dir_->path() / "s1001.yaml", water = dir_->path() / "water.yaml";
  ASSERT_EQ(runPipescan("scene random --seed 1001 --quiet --out " + copy.string()).exit_code, 0);
  core::writeFileAtomic(water, "water: {attenuation_per_m: 0.398, scattering_per_m: 0.219}\n");
  r = runPipescan("closed-loop " + copy.string() + " --water " + water.string() + " --out " +
                  out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("random structure 1001 is the structure being scored"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// A noiseless mission with the scans assembled on the true motion, around a small
// structure (a tee with a valve, an elbow and a socket on its three ports): the rebuilt scene
// validates and matches the true one object for object, pipe for pipe.
TEST(ClosedLoopTwin, NoiselessMissionOfASmallStructureIsRebuiltObjectForObject) {
  TempDir dir;
  const fs::path scene = dir.path() / "small.yaml", orbit = dir.path() / "orbit.yaml";
  core::writeFileAtomic(
      scene,
      "name: small\ntank: {size: [16, 8, 5]}\nobjects:\n"
      "  - {id: tee, model: r-tee, position: [0, 0, 0.6], rotation_deg: [90, 0, 0]}\n"
      "  - {id: valve, model: ball-valve, attach: {port: a, to: tee.b, pipe_length: 0.3}}\n"
      "  - {id: elbow, model: elbow, attach: {port: a, to: tee.a, pipe_length: 0.25}}\n"
      "  - {id: socket, model: r-socket, attach: {port: a, to: tee.c, pipe_length: 0.2}}\n");
  core::writeFileAtomic(
      orbit,
      "name: small-orbit\nmount: {position: [0.6, 0.0, -0.3], tilt_down_deg: 25}\n"
      "trajectory:\n  orbit: {center: [0, 0], radius: 2.6, height: 1.9, stations: 16, "
      "laps: 1, start_angle_deg: -90, hold_s: 2.5, transit_s: 2.0}\n");
  const fs::path db = dir.path() / "db", out = dir.path() / "out";
  ASSERT_EQ(runPipescan("views --mode scanner --crops --quiet --out " + db.string()).exit_code, 0);
  const auto r = runPipescan("closed-loop " + scene.string() + " --trajectory " + orbit.string() +
                             " --noise-scale 0 --deskew truth --db " + db.string() +
                             " --calibration-structures 1 --calibration-scans 3"
                             " --quiet --twin " +
                             (dir.path() / "twin.yaml").string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(readText(dir.path() / "twin.yaml"), readText(out / "twin-cvfh.yaml"));
  const auto check = runPipescan("scene check " + (out / "twin-cvfh.yaml").string());
  EXPECT_EQ(check.exit_code, 0) << check.err;
  const auto m = nlohmann::json::parse(readText(out / "metrics.json"));
  const auto& s = m.at("structure").at("cvfh");
  EXPECT_EQ(s.at("check"), "valid");
  const auto& score = s.at("score");
  EXPECT_EQ(score.at("found"), 4);
  EXPECT_EQ(s.at("objects"), 4);
  EXPECT_EQ(score.at("connections_right"), 3);
  EXPECT_EQ(score.at("twin_connections"), 3);
  // Each object within 2 cm and 3 degrees (a quarter of the smallest object; measured: 3.0 to
  // 8.5 mm and 0.1 degrees once squared, the Elbow's 6 poses of its class the least sure).
  for (const auto& o : score.at("objects")) {
    EXPECT_LT(o.at("position_error_m").get<double>(), 0.02) << o.dump();
    EXPECT_LT(o.at("angle_error_deg").get<double>(), 3.0) << o.dump();
  }
}

}  // namespace
}  // namespace pipescan
