// Sweeps: range scoring, the merge of closed-loop cells into one table, and the
// charts it draws.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "../TestUtil.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Chart.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/experiment/SweepMerge.hpp"
#include "pipescan/recognition/scoring/ClosedLoopScore.hpp"

namespace pipescan {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(Scoring, ByRangeBinsObservationsByTheirDistanceFromTheScanner) {
  // Objects at 1.5, 2.0 (an edge belongs to the bin above), 2.9 and 5 m; a false detection at
  // 1 m is not counted.
  std::vector<std::vector<recognition::Observation>> scans(1);
  std::vector<std::vector<int>> given(1);
  auto add = [&](double x, double y, int truth, int g) {
    recognition::Observation o;
    o.position = {x, y, 0};
    o.class_id = truth;
    o.instance = truth > 0 ? 1 : -1;
    scans[0].push_back(o);
    given[0].push_back(g);
  };
  add(1.5, 0, 2, 2), add(0, 2.0, 3, 1), add(2.9, 0, 4, 4), add(3, 4, 5, 5), add(1, 0, 0, 2);
  const auto bins = recognition::scoreByRange(scans, given, {2.0, 3.0});
  ASSERT_EQ(bins.size(), 3u);
  EXPECT_EQ(bins[0].observations, 1);
  EXPECT_EQ(bins[0].correct, 1);
  EXPECT_EQ(bins[1].observations, 2);  // 2.0 and 2.9
  EXPECT_EQ(bins[1].correct, 1);
  EXPECT_EQ(bins[2].observations, 1);  // 5 m
  EXPECT_EQ(bins[2].correct, 1);
  EXPECT_DOUBLE_EQ(bins[1].from_m, 2.0);
  EXPECT_TRUE(std::isinf(bins[2].to_m));
}

// A closed loop's metrics.json as runClosedLoop writes it (the keys merge reads): one set-up,
// CVFH only, `right` of `n` observations of class 2 given class 2, the others class 3.
json cellMetrics(const std::string& scene, const std::string& noise, int n, int right) {
  json method = {{"counts", std::vector<std::vector<int>>(6, std::vector<int>(6, 0))},
                 {"unrecognised", std::vector<int>(6, 0)},
                 {"average_recognition_percent", 100.0 * right / n},
                 {"mean_precision", 0.5},
                 {"by_range",
                  {{{"from_m", 0.0}, {"to_m", 2.5}, {"observations", n}, {"correct", right}},
                   {{"from_m", 2.5}, {"to_m", nullptr}, {"observations", 0}, {"correct", 0}}}}};
  method["counts"][1][1] = right;
  method["counts"][1][2] = n - right;
  json tracking = {{"pairing_precision", 1.0}, {"purity", 1.0}, {"fragmentation", 1.0}};
  return {{"settings", {{"scene", scene}, {"noise_scale", noise}, {"seed", "1"}}},
          {"scans", 3},
          {"observations", n},
          {"false_detections", 0},
          {"tracking", {{"ijcbb", tracking}, {"icnn", tracking}}},
          {"headline_setup", "paper"},
          {"setups",
           {{{"name", "paper"},
             {"descriptors",
              {{"cvfh", {{"descriptor", method}, {"bayesian", method}, {"semantic", method}}}}}}}}};
}

void writeCell(const fs::path& dir, const json& metrics) {
  fs::create_directories(dir);
  core::writeFileAtomic(dir / "metrics.json", metrics.dump(1));
}

TEST(Sweep, MergeIsTheSameBytesWhateverTheOrderOfTheCells) {
  test::TempDir tmp;
  const fs::path cells = tmp.path() / "cells";
  writeCell(cells / "s10_noise1", cellMetrics("random-10", "1", 10, 5));
  writeCell(cells / "s2_noise1", cellMetrics("random-2", "1", 4, 4));
  writeCell(cells / "s2_noise2", cellMetrics("random-2", "2", 4, 1));
  const auto forward =
      experiment::readSweepCells({cells / "s10_noise1", cells / "s2_noise1", cells / "s2_noise2"});
  const auto backward =
      experiment::readSweepCells({cells / "s2_noise2", cells / "s2_noise1", cells / "s10_noise1"});
  // Natural order: s2 before s10.
  ASSERT_EQ(forward.size(), 3u);
  EXPECT_EQ(forward[0].name, "s2_noise1");
  EXPECT_EQ(forward[2].name, "s10_noise1");
  experiment::writeSweepMerge(forward, tmp.path() / "a");
  experiment::writeSweepMerge(backward, tmp.path() / "b");
  test::expectSameFolders(tmp.path() / "a", tmp.path() / "b");

  const std::string table = test::readText(tmp.path() / "a" / "table.csv");
  // One header and one row a cell; the settings in their columns, the rates after.
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 4);
  EXPECT_NE(table.find("\ns2_noise2,random-2,,1,2,"), std::string::npos) << table;
  EXPECT_NE(table.find(",25.00,25.00,25.00,,,\n"), std::string::npos) << table;
  // Pooled per class: class 2 seen 18 times, 10 right.
  const std::string classes = test::readText(tmp.path() / "a" / "by-class.csv");
  EXPECT_NE(classes.find("s10_noise1,cvfh,descriptor,2,10,5\n"), std::string::npos) << classes;
  const std::string report = test::readText(tmp.path() / "a" / "report.md");
  EXPECT_NE(report.find("| Elbow | 55.6 |"), std::string::npos) << report;  // 10 of 18
  EXPECT_NE(report.find("**noise_scale** (1, 2)"), std::string::npos) << report;
  // Mean of the cells' rates (50, 100, 25), not of the pooled counts.
  EXPECT_NE(report.find("| CVFH | DESC | 3 | 58.3 | 50.0 | 25.0 | 100.0 |"), std::string::npos)
      << report;
}

TEST(Sweep, MergeRefusesWhatIsNotACellNamingTheFile) {
  test::TempDir tmp;
  writeCell(tmp.path() / "a" / "x", cellMetrics("random-1", "1", 2, 1));
  writeCell(tmp.path() / "b" / "x", cellMetrics("random-1", "2", 2, 1));
  try {
    experiment::readSweepCells({tmp.path() / "a" / "x", tmp.path() / "b" / "x"});
    FAIL() << "two cells named x were taken";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("two cells are named 'x'"), std::string::npos);
  }
  json broken = cellMetrics("random-1", "1", 2, 1);
  broken["setups"][0]["descriptors"]["cvfh"]["bayesian"].erase("counts");
  writeCell(tmp.path() / "c", broken);
  try {
    experiment::readSweepCells({tmp.path() / "c"});
    FAIL() << "metrics without counts were taken";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find((tmp.path() / "c" / "metrics.json").string()),
              std::string::npos)
        << e.what();
  }
  core::writeFileAtomic(tmp.path() / "d" / "metrics.json", "{\"views\": []}");
  EXPECT_THROW(experiment::readSweepCells({tmp.path() / "d"}), core::InputError);
  EXPECT_THROW(experiment::readSweepCells({tmp.path() / "missing"}), core::InputError);
}

TEST(Chart, BarsReachTheirValueAndLinesTheirPoints) {
  core::BarChart bars;
  bars.groups = {"a"};
  bars.series = {"half"};
  bars.colours = {{200, 0, 0}};
  bars.values = {{50.0}};
  const core::Image b = core::renderBarChart(bars);
  // The bar's column: red from the 50 % line down to the axis, white above it.
  int top = -1, bottom = -1;
  for (int y = 0; y < b.height; ++y)
    if (b.at(110, y) == core::Rgb{200, 0, 0}) {
      if (top < 0) top = y;
      bottom = y;
    }
  // Plot from y = 60 to y = 480 (560 minus the 80 below): 50 % at 270.
  EXPECT_NEAR(top, 270, 1);
  EXPECT_NEAR(bottom, 479, 1);

  core::LineChart line;
  line.series = {{"s", {{0.0, 0.0}, {1.0, 100.0}}, {0, 0, 200}}};
  const core::Image l = core::renderLineChart(line);
  // The markers sit at the plot's corners (x padded by 5 % of the range each side).
  const int plot_w = 980 - 80 - 300;
  const int x0 = 80 + static_cast<int>(std::lround(plot_w * 0.05 / 1.1));
  EXPECT_EQ(l.at(x0, 480), (core::Rgb{0, 0, 200}));
  EXPECT_EQ(l.at(80 + plot_w - (x0 - 80), 60), (core::Rgb{0, 0, 200}));
}

}  // namespace
}  // namespace pipescan
