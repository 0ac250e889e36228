// The command's contract under bad input and a hostile environment, class by class:
// the command, the exit code, the one line, and the output location's state afterwards.

#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../TestUtil.hpp"

namespace pipescan::test {
namespace {

namespace fs = std::filesystem;

const std::string kScene = (sourceDir() / "scenes" / "test-structure.yaml").string();
const std::string kMission = (sourceDir() / "scenes" / "test-mission.yaml").string();

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The test mission with one line replaced (a value out of range).
fs::path missionWith(const fs::path& dir, const std::string& from, const std::string& to) {
  std::string text = readText(kMission);
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const fs::path file = dir / "mission.yaml";
  writeText(file, text);
  return file;
}

// Exit 2, one line on stderr that contains `expected`, and `out` not created.
void expectRefused(const std::string& args, const std::string& expected, const fs::path& out) {
  const RunResult r = runPipescan(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  std::error_code ec;  // (a name too long makes the non-throwing exists() fail: not there)
  EXPECT_FALSE(fs::exists(out, ec)) << args << ": left " << out;
}

TEST(Hardening, NonFiniteAndOutOfRangeOptionsAreRefusedBeforeAnyWork) {
  TempDir dir;
  const fs::path out = dir.path() / "s.pcd";
  const std::string scan = "scan " + kScene + " --out " + out.string() + " ";
  expectRefused(scan + "--from nan,0,0", "--from: must be a finite number, got nan", out);
  expectRefused(scan + "--yaw-rate inf", "--yaw-rate", out);
  expectRefused(scan + "--velocity 1e300,0,0", "--velocity", out);
  expectRefused(scan + "--noise-scale nan", "--noise-scale", out);
  expectRefused(scan + "--seed -1", "--seed: must be a whole number", out);
  expectRefused(scan + "--seed nan", "--seed: must be a whole number", out);
  expectRefused(
      "scene render " + kScene + " --out " + (dir.path() / "r.png").string() + " --from inf,0,0",
      "--from", dir.path() / "r.png");
  expectRefused("scene random --out " + (dir.path() / "r.yaml").string() + " --size nan,1,1",
                "--size", dir.path() / "r.yaml");
  expectRefused("views --out " + (dir.path() / "v").string() + " --resolution nan", "--resolution",
                dir.path() / "v");
}

TEST(Hardening, InputsThatAreNotRegularFilesOrTooBigAreRefused) {
  TempDir dir;
  const fs::path out = dir.path() / "s.pcd";
  // /dev/zero was once read without end; a folder looped in PCL's header reader.
  expectRefused("scan /dev/zero --out " + out.string(), "/dev/zero: is not a regular file", out);
  expectRefused("scan " + kScene + " --profile /dev/zero --out " + out.string(),
                "/dev/zero: is not a regular file", out);
  expectRefused("scan " + dir.path().string() + " --out " + out.string(), "is a folder", out);
  expectRefused("mission " + kScene + " --trajectory /dev/zero --out " + out.string(),
                "/dev/zero: is not a regular file", out);
}

TEST(Hardening, SizesAFileCanAskForAreBounded) {
  TempDir dir;
  const fs::path out = dir.path() / "m";
  const std::string mission = "mission " + kScene + " --out " + out.string() + " --trajectory ";
  expectRefused(mission + missionWith(dir.path(), "stations: 100 ", "stations: 100000 ").string(),
                "stations must be a whole number 1 to 10000", out);
  // 120 bytes of orbit once asked for 4.4 GB (1 kHz navigation over 5000 s transits).
  std::string bomb = readText(kMission);
  bomb.replace(bomb.find("rate_hz: 10"), 11, "rate_hz: 1000");
  bomb.replace(bomb.find("transit_s: 2.0"), 14, "transit_s: 5000");
  writeText(dir.path() / "bomb.yaml", bomb);
  expectRefused(mission + (dir.path() / "bomb.yaml").string(), "navigation samples, more than",
                out);
  expectRefused(
      mission + missionWith(dir.path(), "dvl_noise_mps: 0.01", "dvl_noise_mps: 1e300").string(),
      "dvl_noise_mps must be at most 10 m/s", out);
  expectRefused(
      mission + missionWith(dir.path(), "jump_sigma_m: 0.2", "jump_sigma_m: 1e300").string(),
      "jump_sigma_m must be at most 100 m", out);
  writeText(dir.path() / "lines.yaml", "timing: {lines: 1e9}\n");
  expectRefused("scan " + kScene + " --profile " + (dir.path() / "lines.yaml").string() +
                    " --out " + (dir.path() / "s.pcd").string(),
                "lines must be a whole number 1 to 20000", dir.path() / "s.pcd");
}

TEST(Hardening, OutputLocationsThatCannotBeWrittenAreRefusedAndNeverReplaced) {
  TempDir dir;
  writeText(dir.path() / "file", "x");
  expectRefused("scan " + kScene + " --out " + (dir.path() / "file" / "s.pcd").string(),
                "is under " + (dir.path() / "file").string() + ", not a folder",
                dir.path() / "file" / "s.pcd");
  const std::string long_name(300, 'a');
  expectRefused("scan " + kScene + " --out " + (dir.path() / (long_name + ".pcd")).string(),
                "a name may have 255", dir.path() / (long_name + ".pcd"));
  // A FIFO stands for any device node (`--out /dev/null` run as root once replaced the device
  // with a regular file): refused, and still a FIFO afterwards.
  const fs::path fifo = dir.path() / "fifo.pcd";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const RunResult r = runPipescan("scan " + kScene + " --out " + fifo.string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("never replaces"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_fifo(fifo));
  expectRefused("mission " + kScene + " --trajectory " + kMission + " --out " +
                    (dir.path() / "file").string(),
                "is a file; give a folder", dir.path() / "nothing");
}

// A small tmpfs where the machine allows mounting one (root in a container that permits it).
class FullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    disk_ = dir_.path() / "disk";
    fs::create_directories(disk_);
    if (::geteuid() != 0 || ::mount("tmpfs", disk_.c_str(), "tmpfs", 0, "size=1m") != 0)
      GTEST_SKIP() << "cannot mount a 1 MB tmpfs here (not root, or no permission to mount): "
                      "the full-disk cases are not run";
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount2(disk_.c_str(), MNT_DETACH);
  }
  void grow() { ASSERT_EQ(::mount("tmpfs", disk_.c_str(), "tmpfs", MS_REMOUNT, "size=64m"), 0); }
  // Exit 1, one line naming `path` and the reason.
  void expectDiskFull(const RunResult& r) {
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  std::vector<std::string> entries(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      names.push_back(fs::relative(e.path(), disk_).string());
    return names;
  }
  TempDir dir_;
  fs::path disk_;
  bool mounted_ = false;
};

TEST_F(FullDisk, WritesFailWithTheReasonAndLeaveNothingPartial) {
  // A 6 MB cloud (PCL's own writer maps the file and died of SIGBUS here), a PLY, a PNG of
  // 4000 x 4000 (stb's writer left a truncated file and success).
  expectDiskFull(runPipescan("scan " + kScene + " --quiet --out " + (disk_ / "s.pcd").string()));
  expectDiskFull(runPipescan("scan " + kScene + " --quiet --out " + (disk_ / "s.ply").string()));
  expectDiskFull(runPipescan("scene render " + kScene + " --width 4000 --height 4000 --out " +
                             (disk_ / "r.png").string()));
  EXPECT_TRUE(entries(disk_).empty()) << ::testing::PrintToString(entries(disk_));
}

TEST_F(FullDisk, AViewDatabaseResumesToTheSameBytesOnceThereIsRoom) {
  const std::string args = " --level 0 --quiet --threads 2 --out ";
  expectDiskFull(runPipescan("views" + args + (disk_ / "db").string()));
  for (const auto& name : entries(disk_))
    EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name << " left behind";
  grow();
  ASSERT_EQ(runPipescan("views" + args + (disk_ / "db").string()).exit_code, 0);
  ASSERT_EQ(runPipescan("views" + args + (dir_.path() / "whole").string()).exit_code, 0);
  expectSameFolders(disk_ / "db", dir_.path() / "whole");
}

// SIGKILL right before or after the n-th rename (tests/support/KillAtRename.c): every state a
// killed job can leave its folder in. The rerun must finish with the bytes of a run never
// killed.
class KillAtRename : public ::testing::Test {
 protected:
  void SetUp() override {
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "LD_PRELOAD of the shim cannot come before AddressSanitizer's runtime";
#endif
  }
  // How many renames `command + out` makes when nothing kills it.
  int renames(const std::string& command, const fs::path& out) {
    const fs::path count = out.string() + ".renames";
    const RunResult r = runPipescanWithEnv(std::string("LD_PRELOAD=") + PIPESCAN_KILL_SHIM +
                                               " PIPESCAN_COUNT_RENAMES_TO=" + count.string(),
                                           command + out.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return std::stoi(readText(count));
  }
  // Kills `command + out` before and after each rename in `points`, reruns it, and expects
  // the folder of a run never killed.
  void killAt(const std::string& command, const std::vector<int>& points, const fs::path& dir,
              const fs::path& whole) {
    for (int n : points) {
      for (const char* when : {"before", "after"}) {
        const fs::path out = dir / ("k" + std::to_string(n) + when);
        const RunResult killed = runPipescanWithEnv(
            std::string("LD_PRELOAD=") + PIPESCAN_KILL_SHIM +
                " PIPESCAN_KILL_AT_RENAME=" + std::to_string(n) + " PIPESCAN_KILL_WHEN=" + when,
            command + out.string());
        // Ended by SIGKILL: the shell reports it as a signal or as 128 + 9.
        EXPECT_TRUE(killed.exit_code == -1 || killed.exit_code == 137)
            << "not killed " << when << " rename " << n << ": " << killed.exit_code;
        const RunResult rerun = runPipescan(command + out.string());
        EXPECT_EQ(rerun.exit_code, 0) << "killed " << when << " rename " << n << ": " << rerun.err;
        expectSameFolders(out, whole);
        fs::remove_all(out);
      }
    }
  }
};

TEST_F(KillAtRename, AMissionResumesFromEveryInstant) {
  TempDir dir;
  const std::string command =
      "mission " + kScene + " --trajectory " + kMission + " --scans 2 --threads 2 --quiet --out ";
  const int n = renames(command, dir.path() / "whole");
  // mission.key, navigation.csv, 2 x (cloud, sidecar), 2 pictures, manifest.
  EXPECT_EQ(n, 9);
  std::vector<int> every;
  for (int i = 1; i <= n; ++i) every.push_back(i);
  killAt(command, every, dir.path(), dir.path() / "whole");
}

TEST_F(KillAtRename, AViewDatabaseResumesFromItsFirstAndLastInstants) {
  TempDir dir;
  // Level 0: 12 views of each of the 6 models, a cloud and a record each, between the key and
  // the manifest (the key's rename is the first, the manifest's the last).
  const std::string command = "views --level 0 --threads 2 --quiet --out ";
  const int n = renames(command, dir.path() / "whole");
  EXPECT_GT(n, 70);
  killAt(command, {1, 2, 3, n - 1, n}, dir.path(), dir.path() / "whole");
}

TEST(Hardening, AResumedMissionRedoesADamagedScanAndDropsScansBeyondTheCount) {
  TempDir dir;
  const std::string command =
      "mission " + kScene + " --trajectory " + kMission + " --threads 2 --quiet --out ";
  const fs::path damaged = dir.path() / "damaged", whole = dir.path() / "whole";
  ASSERT_EQ(runPipescan(command + whole.string() + " --scans 2").exit_code, 0);
  ASSERT_EQ(runPipescan(command + damaged.string() + " --scans 3").exit_code, 0);
  // One byte of the first cloud's header changed: its sidecar's checksum no longer matches.
  {
    std::fstream f(damaged / "scans" / "scan-0000.pcd",
                   std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(2);
    f.put('X');
  }
  const RunResult r = runPipescan(command + damaged.string() + " --scans 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(damaged / "scans" / "scan-0002.pcd"));
  expectSameFolders(damaged, whole);
}

TEST(Hardening, StationTimesTheClockCannotTellApartAreRefused) {
  TempDir dir;
  const fs::path out = dir.path() / "m";
  const std::string mission = "mission " + kScene + " --out " + out.string() + " --trajectory ";
  // 1e-300 s once gave two waypoints one time and aborted the trajectory's own check.
  expectRefused(mission + missionWith(dir.path(), "hold_s: 2.5", "hold_s: 1e-300").string(),
                "mission.yaml:16: hold_s must be 0.001 to 86400 s (got 1e-300)", out);
  expectRefused(mission + missionWith(dir.path(), "transit_s: 2.0", "transit_s: 1e-300").string(),
                "transit_s must be 0.001 to 86400 s", out);
  expectRefused(
      mission +
          missionWith(dir.path(), "transit_s: 2.0", "transit_s: 2\n    start_s: 1e300").string(),
      "start_s must be 0 to 1e+07 s", out);
  writeText(dir.path() / "listed.yaml",
            "trajectory:\n  waypoints:\n    - {t: 1e300, position: [0, 0, 2]}\n"
            "    - {t: 1e300, position: [1, 0, 2]}\n");
  expectRefused(mission + (dir.path() / "listed.yaml").string(), "t must be within +-1e+07 s", out);
}

TEST(Hardening, AResumedMissionRedoesAScanWhoseSidecarLostAKey) {
  TempDir dir;
  const std::string command =
      "mission " + kScene + " --trajectory " + kMission + " --scans 2 --threads 2 --quiet --out ";
  const fs::path edited = dir.path() / "edited", whole = dir.path() / "whole";
  ASSERT_EQ(runPipescan(command + whole.string()).exit_code, 0);
  ASSERT_EQ(runPipescan(command + edited.string()).exit_code, 0);
  // The cloud's size and checksum still match the sidecar; only objects_in_view is gone.
  const fs::path sidecar = edited / "scans" / "scan-0001.json";
  std::string text = readText(sidecar);
  const std::size_t key = text.find("\"objects_in_view\"");
  ASSERT_NE(key, std::string::npos);
  text.replace(key, std::string("\"objects_in_view\"").size(), "\"objects_lost\"");
  writeText(sidecar, text);
  const RunResult r = runPipescan(command + edited.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  expectSameFolders(edited, whole);
}

TEST(Hardening, EmptyAndOverLongOptionValuesAreRefusedByName) {
  TempDir dir;
  const fs::path out = dir.path() / "s.pcd", m = dir.path() / "m";
  const std::string scan = "scan " + kScene + " --out " + out.string() + " ";
  const std::string mission = "mission " + kScene + " --out " + m.string() + " ";
  expectRefused(scan + "--profile ''", "--profile: must not be empty", out);
  expectRefused(mission + "--trajectory " + kMission + " --profile ''",
                "--profile: must not be empty", m);
  expectRefused(mission + "--trajectory ''", "--trajectory: must not be empty", m);
  expectRefused(scan + "--models ''", "--models: must not be empty", out);
  expectRefused("confusion --db " + dir.path().string() + " --sweep-noise ''",
                "--sweep-noise: must not be empty", dir.path() / "nothing");
  const std::string long_name(300, 'p');
  expectRefused(scan + "--profile " + (dir.path() / long_name).string(),
                "--profile: has a part longer than 255 bytes", out);
  expectRefused(mission + "--trajectory " + (dir.path() / long_name).string(),
                "--trajectory: has a part longer than 255 bytes", m);
  expectRefused("scene check " + (dir.path() / long_name).string(),
                "SCENE: has a part longer than 255 bytes", dir.path() / "nothing");
  // Inputs are checked where they are given, so the line names the option too.
  expectRefused(scan + "--profile /dev/null", "--profile: /dev/null: is not a regular file", out);
  expectRefused(mission + "--trajectory " + dir.path().string(), "--trajectory: ", m);
  expectRefused(scan + "--models /dev/null", "--models: /dev/null: is not a folder", out);
}

TEST(Hardening, MessagesNameTheFileAndStayOnOneLine) {
  TempDir dir;
  const fs::path out = dir.path() / "s.pcd";
  // The reconstruction believes the mirror 50 m off: its laser sheet never crosses the camera's
  // view, so the pinhole model cannot be calibrated; the error names the profile's file.
  const fs::path far = dir.path() / "far-baseline.yaml";
  writeText(far, "calibration_error: {baseline_m: 50}\n");
  expectRefused("scan " + kScene + " --reconstruction pinhole --profile " + far.string() +
                    " --out " + out.string(),
                far.string() + ": the camera sees only", out);
  expectRefused("mission " + kScene + " --trajectory " + kMission +
                    " --reconstruction pinhole --profile " + far.string() + " --out " +
                    (dir.path() / "m").string(),
                far.string() + ": the camera sees only", dir.path() / "m");
  // A key with a NUL and a newline in it is quoted escaped, on the one line.
  const fs::path nul = dir.path() / "nul.yaml";
  writeText(nul, "\"bad\\0key\\nhere\": 1\n");
  expectRefused("scan " + kScene + " --profile " + nul.string() + " --out " + out.string(),
                "unknown key 'bad\\x00key\\x0ahere'", out);
  // Pipes 8 m long cannot fit the 1.4 m box: what was asked for is wrong, so exit 2.
  expectRefused("scene random --max-pipe 0x1p3 --out " + (dir.path() / "r.yaml").string(),
                "could place only", dir.path() / "r.yaml");
}

TEST(Hardening, PclPrintsNothingOfItsOwn) {
  TempDir dir;
  // Points reconstructed 50 m and more out: a voxel grid over that extent overflows PCL's
  // index, which PCL says in lines of its own unless its console is silenced.
  const fs::path far = dir.path() / "far-baseline.yaml";
  writeText(far, "calibration_error: {baseline_m: 50}\n");
  const fs::path scan = dir.path() / "s.pcd";
  ASSERT_EQ(runPipescan("scan " + kScene + " --quiet --profile " + far.string() + " --out " +
                        scan.string())
                .exit_code,
            0);
  const RunResult db =
      runPipescan("views --level 0 --quiet --threads 2 --out " + (dir.path() / "db").string());
  ASSERT_EQ(db.exit_code, 0) << db.err;
  const RunResult r =
      runPipescan("recognize " + scan.string() + " --quiet --db " + (dir.path() / "db").string() +
                  " --out " + (dir.path() / "r").string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("[pcl::"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pipescan::test
