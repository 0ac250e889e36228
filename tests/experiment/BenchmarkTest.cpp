// The experiment layer's pieces of the benchmark: the structure hash the calibration refuses
// by, the water file, the split file's refusals and the bootstrap report.
#include <gtest/gtest.h>

#include "../TestUtil.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Paths.hpp"
#include "pipescan/experiment/Benchmark.hpp"
#include "pipescan/experiment/TrueStructure.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan {
namespace {

namespace fs = std::filesystem;

const char* kTwoValves = R"(name: %s
water: {attenuation_per_m: %s}
objects:
  - {id: %s, model: ball-valve, position: [%s, 0, 0.3]}
  - {id: b, model: butterfly-valve, position: [0.5, 0, 0.3]}
pipes:
  - {from: %s.b, to: b.a}
)";

std::string twoValves(const char* name, const char* c, const char* id, const char* x) {
  char text[1024];
  std::snprintf(text, sizeof text, kTwoValves, name, c, id, x, id);
  return text;
}

sim::Scene load(const test::TempDir& dir, const std::string& text, const char* file) {
  core::writeFileAtomic(dir.path() / file, text);
  return sim::loadScene(dir.path() / file, core::dataDir() / "models");
}

TEST(Benchmark, StructureHashIgnoresNamesAndWaterButNotPoses) {
  test::TempDir dir;
  const auto a = experiment::structureHash(load(dir, twoValves("one", "0.2", "a", "0"), "a.yaml"));
  const auto renamed =
      experiment::structureHash(load(dir, twoValves("two", "0.4", "z", "0"), "b.yaml"));
  const auto moved =
      experiment::structureHash(load(dir, twoValves("one", "0.2", "a", "-0.01"), "c.yaml"));
  EXPECT_EQ(a, renamed);
  EXPECT_NE(a, moved);  // one object 1 cm away, the pipe 1 cm longer
  EXPECT_EQ(a.size(), 16u);
}

TEST(Benchmark, WaterFileReplacesTheScenesAndNamesItsErrors) {
  test::TempDir dir;
  core::writeFileAtomic(dir.path() / "w.yaml",
                        "water: {attenuation_per_m: 0.398, scattering_per_m: 0.219}\n");
  const sim::Water w = sim::loadWater(dir.path() / "w.yaml");
  EXPECT_DOUBLE_EQ(w.attenuation_per_m, 0.398);
  EXPECT_DOUBLE_EQ(w.scattering_per_m, 0.219);
  core::writeFileAtomic(dir.path() / "bad.yaml", "water:\n  scattering_per_m: 0.5\n");
  try {
    (void)sim::loadWater(dir.path() / "bad.yaml");
    ADD_FAILURE() << "scattering above the default attenuation loaded";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.file(), (dir.path() / "bad.yaml").string());
    EXPECT_EQ(e.line(), 2);
  }
  // Water that would leave a scan without a point is refused where it is read.
  core::writeFileAtomic(dir.path() / "murk.yaml", "water: {attenuation_per_m: 1e300}\n");
  EXPECT_THROW((void)sim::loadWater(dir.path() / "murk.yaml"), core::InputError);
}

TEST(Benchmark, SplitFilesAreRefusedWithFileAndLine) {
  test::TempDir dir;
  const std::string head =
      "split: mine\ndefaults: {orbit: " + (core::dataDir() / "scenes/random-orbit.yaml").string() +
      ", survey: " + (core::dataDir() / "benchmark/missions/survey.yaml").string() +
      "}\nstructures:\n";
  auto refused = [&](const std::string& body, const std::string& what, int line) {
    core::writeFileAtomic(dir.path() / "s.yaml", head + body);
    try {
      (void)experiment::loadBenchmarkSplit(dir.path() / "s.yaml");
      ADD_FAILURE() << "accepted: " << body;
    } catch (const core::InputError& e) {
      EXPECT_NE(e.reason().find(what), std::string::npos) << e.what();
      EXPECT_EQ(e.line(), line) << e.what();
    }
  };
  refused("  - {name: a, seed: 1, random: {}}\n  - {name: b, seed: 1, random: {}}\n",
          "seed 1 is listed twice (first on line 4)", 5);
  refused("  - {name: a, seed: 1, random: {}}\n  - {name: a, seed: 2, random: {}}\n",
          "name 'a' is listed twice", 5);
  refused("  - {name: a, seed: 1, random: {objects: 0}}\n", "objects must be 1 to 40", 4);
  refused("  - {name: a, seed: 1}\n", "exactly one of random, scene", 4);
  refused("  - {name: a, seed: 1, random: {}, colour: red}\n", "unknown key 'colour'", 4);
  refused("  - {name: A, seed: 1, random: {}}\n", "lower-case letters", 4);
  refused("  - {name: a, seed: 1, mission: nowhere}\n", "mission: no mission folder", 4);
  refused("  - {name: a, seed: 1, random: {}, mission: nowhere}\n", "exactly one of", 4);
  // A mission folder stands for a structure and its missions.
  core::writeFileAtomic(dir.path() / "dive" / "manifest.json", "{}");
  core::writeFileAtomic(dir.path() / "s.yaml", head + "  - {name: d, seed: 3, mission: dive}\n");
  const auto split = experiment::loadBenchmarkSplit(dir.path() / "s.yaml");
  ASSERT_EQ(split.structures.size(), 1u);
  EXPECT_EQ(split.structures[0].mission, dir.path() / "dive");
  // The shipped splits load, with the structures the README says.
  const auto dev = experiment::loadBenchmarkSplit(core::dataDir() / "benchmark/dev.yaml");
  const auto test = experiment::loadBenchmarkSplit(core::dataDir() / "benchmark/test.yaml");
  EXPECT_EQ(dev.structures.size(), 22u);
  EXPECT_EQ(test.structures.size(), 27u);
  for (const auto& t : test.structures)
    for (const auto& d : dev.structures) EXPECT_NE(t.seed, d.seed) << t.name << " " << d.name;
}

}  // namespace
}  // namespace pipescan
