#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "../TestUtil.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/sim/mission/Mission.hpp"
#include "pipescan/sim/mission/Navigation.hpp"
#include "pipescan/sim/mission/Trajectory.hpp"
#include "pipescan/sim/scanner/ScanOutput.hpp"

extern char** environ;

namespace pipescan::test {
namespace {

namespace fs = std::filesystem;

sim::NavigationConfig perfectNavigation() {
  sim::NavigationConfig c;
  c.dvl_noise_mps = 0;
  c.dvl_bias_mps.setZero();
  c.dvl_dropout_rate_per_s = 0;
  c.heading_noise_rad = 0;
  c.attitude_noise_rad = 0;
  c.depth_noise_m = 0;
  c.jump_rate_per_s = 0;
  c.jump_rate_near_wall_per_s = 0;
  return c;
}

std::vector<sim::Waypoint> randomWaypoints(std::uint64_t seed, int n) {
  core::Rng rng(seed);
  std::vector<sim::Waypoint> w;
  double t = 0;
  for (int i = 0; i < n; ++i) {
    sim::Waypoint p;
    t += rng.uniform(0.5, 3.0);
    p.t_s = t;
    p.position_m = Eigen::Vector3d(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(1, 3));
    p.orientation = sim::orientationFromRpy(0, 0, rng.uniform(-M_PI, M_PI));
    w.push_back(p);
    if (i % 3 == 1) {  // a hold: the same place again
      t += 1.0;
      p.t_s = t;
      w.push_back(p);
    }
  }
  return w;
}

TEST(Trajectory, PassesThroughWaypointsAndIsContinuous) {
  const auto waypoints = randomWaypoints(3, 12);
  const sim::WaypointTrajectory traj(waypoints);
  for (const auto& w : waypoints) {
    const Eigen::Isometry3d T = traj.T_world_body(w.t_s);
    EXPECT_LT((T.translation() - w.position_m).norm(), 1e-12);
    EXPECT_LT(Eigen::Quaterniond(T.linear()).angularDistance(w.orientation), 1e-9);
  }
  // C1 position: left and right one-sided velocities agree at every interior waypoint, and
  // the position moves by no more than |v| h across a small step h.
  const double h = 1e-6;
  for (std::size_t i = 1; i + 1 < waypoints.size(); ++i) {
    const double t = waypoints[i].t_s;
    const Eigen::Vector3d p = traj.T_world_body(t).translation();
    const Eigen::Vector3d left = (p - traj.T_world_body(t - h).translation()) / h;
    const Eigen::Vector3d right = (traj.T_world_body(t + h).translation() - p) / h;
    EXPECT_LT((left - right).norm(), 1e-4) << "at waypoint " << i;
    const double turn = Eigen::Quaterniond(traj.T_world_body(t - h).linear())
                            .angularDistance(Eigen::Quaterniond(traj.T_world_body(t + h).linear()));
    EXPECT_LT(turn, 1e-4) << "orientation jumps at waypoint " << i;
  }
  // Holds stay put: between two waypoints at one place the vehicle does not move.
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i)
    if ((waypoints[i].position_m - waypoints[i + 1].position_m).norm() == 0.0) {
      const double t = 0.5 * (waypoints[i].t_s + waypoints[i + 1].t_s);
      EXPECT_LT((traj.T_world_body(t).translation() - waypoints[i].position_m).norm(), 1e-12);
    }
}

TEST(Trajectory, OrbitStationsFaceTheAxisOnTheEllipse) {
  sim::OrbitConfig c;
  c.center_m = Eigen::Vector2d(0.5, -0.2);
  c.radius_x_m = 4.0;
  c.radius_y_m = 2.5;
  c.height_start_m = 2.0;
  c.height_end_m = 3.0;
  c.stations = 9;
  const auto w = sim::orbitWaypoints(c);
  ASSERT_EQ(w.size(), 18u);  // arrive and leave per station
  for (int i = 0; i < c.stations; ++i) {
    const sim::Waypoint& s = w[2 * i];
    EXPECT_TRUE(s.scan);
    const Eigen::Vector2d d = s.position_m.head<2>() - c.center_m;
    EXPECT_NEAR(std::pow(d.x() / 4.0, 2) + std::pow(d.y() / 2.5, 2), 1.0, 1e-12);
    EXPECT_NEAR(s.position_m.z(), 2.0 + i / 8.0, 1e-12);
    const Eigen::Vector3d forward = s.orientation * Eigen::Vector3d::UnitX();
    EXPECT_NEAR(forward.head<2>().dot(-d.normalized()), 1.0, 1e-12);
    EXPECT_NEAR(forward.z(), 0.0, 1e-12);  // level: roll and pitch zero
  }
}

TEST(Navigation, ZeroNoiseDeadReckoningEqualsTruth) {
  const sim::MissionSpec mission = sim::loadMission(sourceDir() / "scenes" / "test-mission.yaml");
  const sim::VehicleTrajectory truth = sim::missionTrajectory(mission, 5);
  const sim::Tank tank;
  const auto log = sim::simulateNavigation(truth, 0, 120, tank, perfectNavigation(), 5);
  ASSERT_EQ(log.samples.size(), 1201u);
  double worst_m = 0, worst_rad = 0;
  for (const auto& s : log.samples) {
    worst_m = std::max(
        worst_m,
        (s.T_world_body_estimate.translation() - s.T_world_body_true.translation()).norm());
    worst_rad =
        std::max(worst_rad, Eigen::Quaterniond(s.T_world_body_estimate.linear())
                                .angularDistance(Eigen::Quaterniond(s.T_world_body_true.linear())));
  }
  EXPECT_LT(worst_m, 1e-9);
  EXPECT_LT(worst_rad, 1e-9);
  EXPECT_TRUE(log.jumps.empty());
}

// White DVL noise sigma at step dt integrates to a random walk: per horizontal axis the
// position error after T has variance sigma^2 dt T.
TEST(Navigation, DriftGrowsLikeARandomWalk) {
  sim::Waypoint still;
  still.position_m = Eigen::Vector3d(0, 0, 2);
  const sim::WaypointTrajectory truth({still});
  sim::NavigationConfig c = perfectNavigation();
  c.dvl_noise_mps = 0.05;
  const sim::Tank tank;
  const int seeds = 800;
  double sum10 = 0, sum40 = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    const auto log = sim::simulateNavigation(truth, 0, 40, tank, c, seed);
    auto error = [&](std::size_t j) {
      return (log.samples[j].T_world_body_estimate.translation() - still.position_m)
          .head<2>()
          .squaredNorm();
    };
    sum10 += error(100);
    sum40 += error(400);
  }
  // Two axes per seed: 1600 squared normals, whose mean has a relative sigma of 3.5 %.
  const double var10 = sum10 / (2 * seeds), var40 = sum40 / (2 * seeds);
  const double expected10 = 0.05 * 0.05 * 0.1 * 10;
  EXPECT_NEAR(var10 / expected10, 1.0, 0.12);
  EXPECT_NEAR(var40 / (4 * expected10), 1.0, 0.12);
}

TEST(Navigation, ForcedJumpAppearsAtItsTimeWithItsSize) {
  const sim::MissionSpec mission = sim::loadMission(sourceDir() / "scenes" / "test-mission.yaml");
  const sim::VehicleTrajectory truth = sim::missionTrajectory(mission, 1);
  sim::NavigationConfig c = perfectNavigation();
  c.forced_jumps.push_back({12.34, Eigen::Vector3d(0.3, -0.2, 0.0)});
  const auto log = sim::simulateNavigation(truth, 0, 30, sim::Tank{}, c, 1);
  ASSERT_EQ(log.jumps.size(), 1u);
  EXPECT_NEAR(log.jumps[0].t_s, 12.4, 1e-9);  // the first sample after it
  for (const auto& s : log.samples) {
    const Eigen::Vector3d e =
        s.T_world_body_estimate.translation() - s.T_world_body_true.translation();
    const Eigen::Vector3d expected =
        s.t_s < 12.34 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(0.3, -0.2, 0.0);
    EXPECT_LT((e - expected).norm(), 1e-9) << "t = " << s.t_s;
  }
}

TEST(Navigation, ForcedDropoutHoldsTheVelocityForItsSpanOnly) {
  // The default mission read from its file, with a 5 s loss of bottom lock from 20 s written in.
  std::string text = sim::loadMission(sourceDir() / "scenes" / "test-mission.yaml").text;
  text += "  forced_dropouts:\n    - {t: 20, duration_s: 5}\n";
  TempDir dir;
  const auto file = dir.path() / "m.yaml";
  std::ofstream(file) << text;
  const sim::MissionSpec mission = sim::loadMission(file);
  ASSERT_EQ(mission.navigation.forced_dropouts.size(), 1u);
  const sim::VehicleTrajectory truth = sim::missionTrajectory(mission, 1);
  sim::NavigationConfig c = perfectNavigation();
  c.forced_dropouts = mission.navigation.forced_dropouts;
  const auto log = sim::simulateNavigation(truth, 0, 40, sim::Tank{}, c, 1);
  ASSERT_EQ(log.dropouts.size(), 1u);
  for (const auto& s : log.samples) {
    const bool lost = s.t_s - 0.1 >= 20 - 1e-9 && s.t_s - 0.1 < 25 - 1e-9;
    EXPECT_EQ(s.dvl_valid, !lost) << "t = " << s.t_s;
  }
  // Perfect sensors otherwise: the estimate is exact before the loss and off after it (the
  // vehicle changes speed while the held velocity does not).
  const auto error = [&](double t) {
    for (const auto& s : log.samples)
      if (std::abs(s.t_s - t) < 1e-6)
        return (s.T_world_body_estimate.translation() - s.T_world_body_true.translation()).norm();
    return -1.0;
  };
  EXPECT_LT(error(19.9), 1e-9);
  EXPECT_GT(error(26.0), 1e-3);
}

TEST(Navigation, JumpsComeMoreOftenNearWalls) {
  sim::Waypoint w;
  w.position_m = Eigen::Vector3d(0, 3.5, 2);  // 0.5 m from the y = 4 wall
  const sim::WaypointTrajectory near_wall({w});
  w.position_m = Eigen::Vector3d(0, 0, 2);
  const sim::WaypointTrajectory centre({w});
  sim::NavigationConfig c = perfectNavigation();
  c.jump_rate_per_s = 0.01;
  c.jump_rate_near_wall_per_s = 0.2;
  c.near_wall_m = 1.0;
  const auto a = sim::simulateNavigation(near_wall, 0, 1000, sim::Tank{}, c, 2);
  const auto b = sim::simulateNavigation(centre, 0, 1000, sim::Tank{}, c, 2);
  // Poisson counts: 200 +- 14 and 10 +- 3.
  EXPECT_NEAR(static_cast<double>(a.jumps.size()), 200, 50);
  EXPECT_NEAR(static_cast<double>(b.jumps.size()), 10, 9);
}

// A short mission: the default one's first scans, or a small waypoint mission.
std::string missionArgs(const fs::path& out, const std::string& extra = "") {
  return "mission " + (sourceDir() / "scenes" / "test-structure.yaml").string() + " --trajectory " +
         (sourceDir() / "scenes" / "test-mission.yaml").string() + " --out " + out.string() +
         " --models " + (sourceDir() / "models").string() + " --quiet " + extra;
}

// The default mission's first 16 scans (each scan has its own random streams, so the rest
// are the same code on other stations) and its whole navigation log.
TEST(Mission, SameSeedSameBytesWithAnyThreadCount) {
  TempDir dir;
  const auto a = runPipescan(missionArgs(dir.path() / "a", "--scans 16 --threads 2"));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto b = runPipescan(missionArgs(dir.path() / "b", "--scans 16 --threads 1"));
  ASSERT_EQ(b.exit_code, 0) << b.err;
  expectSameFolders(dir.path() / "a", dir.path() / "b");

  const auto manifest = nlohmann::json::parse(readText(dir.path() / "a" / "manifest.json"));
  EXPECT_EQ(manifest.at("scans").size(), 16u);
  for (const auto& f : manifest.at("files"))
    EXPECT_TRUE(fs::exists(dir.path() / "a" / f.get<std::string>())) << f;
  // The navigation log covers the whole mission, with the named columns.
  std::istringstream csv(readText(dir.path() / "a" / "navigation.csv"));
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,x,y,z,roll,pitch,yaw,est_x,est_y,est_z,est_roll,est_pitch,est_yaw,dvl");
  // The last station's hold ends at 99 x 4.5 + 2.5 = 448 s: 4480 steps at 10 Hz.
  EXPECT_EQ(manifest.at("navigation").at("samples").get<std::size_t>(), 4481u);

  const auto c = runPipescan(missionArgs(dir.path() / "c", "--scans 2 --seed 2"));
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(readText(dir.path() / "a" / "scans" / "scan-0001.pcd"),
            readText(dir.path() / "c" / "scans" / "scan-0001.pcd"));
}

TEST(Mission, SidecarHoldsPosesAndObjectsInView) {
  TempDir dir;
  const auto r = runPipescan(missionArgs(dir.path() / "m", "--scans 1 --deskew navigation"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = nlohmann::json::parse(readText(dir.path() / "m" / "scans" / "scan-0000.json"));
  for (const char* key : {"T_world_body_true", "T_world_body_navigation", "T_body_scanner",
                          "T_world_scanner_true", "T_world_scanner_assumed"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s.at("deskew"), "navigation");
  const auto& objects = s.at("objects_in_view");
  ASSERT_GE(objects.size(), 3u);
  // Each object's pose in the scan frame is the world pose seen from the true scanner pose.
  const Eigen::Isometry3d T_ws = sim::poseFromJson(s.at("T_world_scanner_true"));
  for (const auto& o : objects) {
    const Eigen::Isometry3d T_so = sim::poseFromJson(o.at("T_scanner_object"));
    const Eigen::Isometry3d T_wo = sim::poseFromJson(o.at("T_world_object"));
    EXPECT_LT(((T_ws * T_so).matrix() - T_wo.matrix()).norm(), 1e-9);
    EXPECT_GT(o.at("points").get<int>(), 0);
    EXPECT_TRUE(o.contains("group"));
  }
}

// Kill the mission (SIGKILL) once a few scans are on disk, rerun it, and compare with an
// uninterrupted run.
TEST(Mission, KilledAndResumedEqualsUninterrupted) {
  TempDir dir;
  const fs::path killed = dir.path() / "killed";
  const std::string cmd = std::string(PIPESCAN_EXE) + " " + missionArgs(killed, "--scans 12");
  const char* argv[] = {"/bin/sh", "-c", nullptr, nullptr};
  const std::string exec_cmd = "exec " + cmd;
  argv[2] = exec_cmd.c_str();
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(killed / "scans" / "scan-0003.json") &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the mission ended before it was killed";
  ASSERT_FALSE(fs::exists(killed / "manifest.json"));

  // Without --quiet: the summary line says how many scans were resumed.
  std::string loud = missionArgs(killed, "--scans 12");
  loud.replace(loud.find(" --quiet "), 9, " ");
  const auto resumed = runPipescan(loud);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("resumed"), std::string::npos);
  EXPECT_EQ(resumed.out.find("(0 resumed)"), std::string::npos) << resumed.out;
  const auto whole = runPipescan(missionArgs(dir.path() / "whole", "--scans 12"));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  expectSameFolders(killed, dir.path() / "whole");
}

TEST(Mission, BadInputExitsTwoAndWritesNothing) {
  TempDir dir;
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir.path() / name) << text;
    return dir.path() / name;
  };
  const std::string scene = (sourceDir() / "scenes" / "test-structure.yaml").string();
  const std::string models = " --models " + (sourceDir() / "models").string();
  auto run = [&](const fs::path& trajectory, const fs::path& out) {
    return runPipescan("mission " + scene + " --trajectory " + trajectory.string() + " --out " +
                       out.string() + models + " --quiet");
  };
  const auto unknown = write("unknown.yaml", "trajectory:\n  orbit: {radius: 3, stationz: 4}\n");
  auto r = run(unknown, dir.path() / "o1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown.yaml:2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stationz"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "o1"));

  const auto outside = write("outside.yaml", "trajectory:\n  orbit: {radius: 4.5, stations: 4}\n");
  r = run(outside, dir.path() / "o2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("leaves the water"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "o2"));

  const auto into = write("into.yaml", "trajectory:\n  orbit: {radius: 0.5, height: 0.7}\n");
  r = run(into, dir.path() / "o3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("runs into the structure"), std::string::npos) << r.err;

  const auto times =
      write("times.yaml",
            "trajectory:\n  waypoints:\n    - {t: 1, position: [0, -3, 2], scan: true}\n"
            "    - {t: 1, position: [1, -3, 2]}\n");
  r = run(times, dir.path() / "o4");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("times.yaml:4"), std::string::npos) << r.err;

  // A folder holding another mission's output is refused, not overwritten.
  const auto small = write("small.yaml", "trajectory:\n  orbit: {radius: 3, stations: 1}\n");
  ASSERT_EQ(run(small, dir.path() / "o5").exit_code, 0);
  const auto other = write("other.yaml", "trajectory:\n  orbit: {radius: 3.2, stations: 1}\n");
  const std::string before = readText(dir.path() / "o5" / "manifest.json");
  r = run(other, dir.path() / "o5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("different job"), std::string::npos) << r.err;
  EXPECT_EQ(readText(dir.path() / "o5" / "manifest.json"), before);
}

}  // namespace
}  // namespace pipescan::test
