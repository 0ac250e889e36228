// `closed-loop --classifier-cmd NAME=CMD`: another program as a classifier of crops, through
// the stated protocol (a PCD path per line in, a JSON list of six scores per line out).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../TestUtil.hpp"

namespace pipescan::test {
namespace {

namespace fs = std::filesystem;

int lineCount(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

class ClassifierCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(
        runPipescan("views --level 0 --quiet --out " + (dir_.path() / "db").string()).exit_code, 0);
  }
  // A script answering each path with `answer` (a Python expression of the PCD's point
  // count n), or doing `action` instead.
  std::string script(const std::string& name, const std::string& body) {
    const fs::path file = dir_.path() / (name + ".py");
    std::ofstream(file) << "import json, sys\n"
                           "for line in sys.stdin:\n"
                           "    path = line.strip()\n"
                           "    n = int([l for l in open(path, 'rb').read().split(b'\\n')\n"
                           "             if l.startswith(b'POINTS')][0].split()[1])\n"
                        << body;
    return "/usr/bin/python3 " + file.string();
  }
  RunResult loop(const std::string& out, const std::string& extra) {
    fs::create_directories(dir_.path() / "tmp");
    return runPipescanWithEnv(
        "TMPDIR=" + (dir_.path() / "tmp").string(),
        "closed-loop --scans 3 --calibration-structures 1 --calibration-scans 3 "
        "--quiet --db " +
            (dir_.path() / "db").string() + " --out " + (dir_.path() / out).string() + " " + extra);
  }
  TempDir dir_;
};

TEST_F(ClassifierCommand, AProgramAnswersEveryCropAndHasItsOwnRows) {
  // Many points: a big object (class 2); few: class 1. Scores as an object, once as a list.
  const std::string cmd = script("size",
                                 "    s = [0.2] * 6\n    s[1 if n > 2000 else 0] = 1.0\n"
                                 "    print(json.dumps({'scores': s}), flush=True)\n");
  const auto r = loop("out", "--classifier-cmd 'size=" + cmd + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = nlohmann::json::parse(readText(dir_.path() / "out" / "metrics.json"));
  const auto& headline = m.at("setups").back().at("descriptors");
  ASSERT_TRUE(headline.contains("size"));
  // Classes 1 and 2 only: every other column of its descriptor counts is empty.
  const auto& counts = headline.at("size").at("descriptor").at("counts");
  for (const auto& row : counts)
    for (std::size_t c = 2; c < row.size(); ++c) EXPECT_EQ(row[c].get<int>(), 0);
  EXPECT_NE(readText(dir_.path() / "out" / "observations.csv").find("size_descriptor"),
            std::string::npos);
  // The scratch folder is gone with the process.
  EXPECT_TRUE(fs::is_empty(dir_.path() / "tmp"));
}

TEST_F(ClassifierCommand, AProgramThatHangsDiesOrBabblesStopsTheRunWithTheCrop) {
  const std::pair<std::string, std::string> cases[] = {
      {script("hang", "    import time\n    time.sleep(60)\n"), "no answer within 0.5 s"},
      {script("exit", "    sys.exit(3)\n"), "exited"},
      {script("babble", "    print('a valve, I think', flush=True)\n"), "not a JSON list"},
      {script("five", "    print('[1, 0, 0, 0, 0]', flush=True)\n"), "returned 5 scores"},
  };
  for (const auto& [cmd, says] : cases) {
    const auto r = loop("bad", "--classifier-timeout 0.5 --classifier-cmd 'bad=" + cmd + "'");
    EXPECT_EQ(r.exit_code, 1) << cmd << "\n" << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("classifier 'bad'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(" crop "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
  }
  auto r = loop("x", "--classifier-cmd 'Bad Name=true'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--classifier-cmd"), std::string::npos) << r.err;
  r = loop("x", "--classifier-cmd nothing");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("NAME=COMMAND"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pipescan::test
