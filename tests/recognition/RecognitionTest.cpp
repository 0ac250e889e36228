#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "../TestUtil.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/recognition/confusion/Confusion.hpp"
#include "pipescan/recognition/database/Classifier.hpp"
#include "pipescan/recognition/database/ViewDatabase.hpp"
#include "pipescan/recognition/scan/ScanPipeline.hpp"
#include "pipescan/sim/mission/ObjectViews.hpp"

namespace pipescan::test {
namespace {

namespace fs = std::filesystem;
using recognition::DescriptorType;

// Simple shapes in front of the sensor (z = 2.75 m), the same whatever the viewpoint.
recognition::Points shape(int which) {
  recognition::Points p;
  const float d = 0.003f;
  for (float u = -0.1f; u <= 0.1f; u += d)
    for (float v = -0.1f; v <= 0.1f; v += d) {
      if (which == 1) {  // a plane square
        p.emplace_back(u, v, 2.75f);
      } else if (which == 2) {  // the near half of a sphere
        const float r = 0.1f, rho2 = u * u + v * v;
        if (rho2 < r * r) p.emplace_back(u, v, 2.85f - std::sqrt(r * r - rho2));
      } else {  // the near half of a cylinder along x
        const float r = 0.05f;
        if (std::abs(v) < r) p.emplace_back(u, v, 2.8f - std::sqrt(r * r - v * v));
      }
    }
  return p;
}

// Renders class c as the shape `shape_of[c]`: the identity, or a swap of two classes.
class ShapeRenderer final : public recognition::ViewRenderer {
 public:
  explicit ShapeRenderer(std::map<int, int> shape_of) : shape_of_(std::move(shape_of)) {}
  View render(int class_id, const Eigen::Vector3d&, double, std::uint64_t) const override {
    return {shape(shape_of_.at(class_id)), Eigen::Isometry3d::Identity()};
  }
  std::string description() const override { return "test shapes"; }

 private:
  std::map<int, int> shape_of_;
};

recognition::DatabaseConfig shapeConfig() {
  recognition::DatabaseConfig c;
  c.classes = {
      {1, "Plane", "plane", {}}, {2, "Sphere", "sphere", {}}, {3, "Cylinder", "cylinder", {}}};
  c.level = 0;
  return c;
}

const ShapeRenderer kIdentity({{1, 1}, {2, 2}, {3, 3}});

TEST(Recognition, TessellatedSphereHasTheIcosahedronCounts) {
  const std::size_t expected[] = {12, 42, 162};
  for (int level = 0; level <= 2; ++level) {
    const auto v = recognition::tessellatedSphere(level);
    ASSERT_EQ(v.size(), expected[level]);
    double closest = 10;
    for (std::size_t i = 0; i < v.size(); ++i) {
      EXPECT_NEAR(v[i].norm(), 1.0, 1e-12);
      for (std::size_t j = i + 1; j < v.size(); ++j)
        closest = std::min(closest, std::acos(std::clamp(v[i].dot(v[j]), -1.0, 1.0)));
    }
    // Neighbours of the level-0 icosahedron are 63.4 degrees apart; each level about halves it.
    EXPECT_GT(closest, 1.1 / std::pow(2.0, level) * 0.8) << "duplicate viewpoints at " << level;
  }
}

TEST(Recognition, DescriptorsAreTheSameWhenComputedTwiceOnAnyThread) {
  const sim::ObjectViewRenderer sim(sourceDir() / "models", sim::ViewMode::kIdeal);
  const auto view = sim.render(1, Eigen::Vector3d(0.3, -0.8, 0.5).normalized(), 2.75, 0);
  const auto prepared = recognition::preprocess(recognition::cloudPoints(view.cloud));
  ASSERT_GT(prepared.points.size(), 200u);
  for (DescriptorType t : recognition::kAllDescriptors) {
    const auto a = recognition::describe(prepared, t);
    recognition::Descriptors b;
    std::thread other([&] { b = recognition::describe(prepared, t); });
    const auto c = recognition::describe(prepared, t);
    other.join();
    ASSERT_FALSE(a.empty()) << recognition::descriptorName(t);
    EXPECT_EQ(a, b) << recognition::descriptorName(t);
    EXPECT_EQ(a, c) << recognition::descriptorName(t);
    for (const auto& h : a) EXPECT_EQ(h.size(), recognition::descriptorBins(t));
  }
}

TEST(Recognition, DatabaseViewRenderedAgainIsItsOwnNearestView) {
  TempDir dir;
  const sim::ObjectViewRenderer sim(sourceDir() / "models", sim::ViewMode::kIdeal);
  class Adapter final : public recognition::ViewRenderer {
   public:
    explicit Adapter(const sim::ObjectViewRenderer& s) : s_(s) {}
    View render(int c, const Eigen::Vector3d& d, double r, std::uint64_t k) const override {
      const auto v = s_.render(c, d, r, k);
      return {recognition::cloudPoints(v.cloud), v.T_sensor_object};
    }
    std::string description() const override { return "sim ideal"; }

   private:
    const sim::ObjectViewRenderer& s_;
  } renderer(sim);
  recognition::DatabaseConfig config;
  for (const auto& e : sim.catalog()) config.classes.push_back({e.class_id, e.name, e.slug, {}});
  config.level = 0;
  const auto db = recognition::buildDatabase(renderer, config, dir.path() / "db");
  ASSERT_EQ(db.views.size(), 72u);
  for (std::size_t n : {3u, 20u, 41u, 66u}) {
    const auto& v = db.views[n];
    const auto again = renderer.render(v.class_id, v.direction, v.distance_m, 0);
    const auto prepared = recognition::preprocess(again.points);
    for (DescriptorType t : recognition::kAllDescriptors) {
      const auto r = recognition::classify(recognition::describe(prepared, t), db, t);
      EXPECT_EQ(r.view, n) << recognition::descriptorName(t);
      EXPECT_EQ(r.class_id, v.class_id);
      EXPECT_LT(r.distance, 1e-9);
    }
  }
  // The pose of a view: the object's centre lies on the optical axis at the view's distance.
  const auto& v = db.views[7];
  EXPECT_LT((v.T_sensor_object.linear() * v.direction - Eigen::Vector3d(0, 0, -1)).norm(), 1e-9);
}

TEST(Recognition, ConfusionOfAHandCheckableDatabaseIsExact) {
  TempDir dir;
  const auto db = recognition::buildDatabase(kIdentity, shapeConfig(), dir.path() / "db");
  ASSERT_EQ(db.views.size(), 36u);
  recognition::ConfusionConfig config = recognition::confusionDefaults(db, 0.007);
  config.noise_m = 0.0;
  config.views_per_class = 5;
  const auto same = recognition::computeConfusion(db, kIdentity, {DescriptorType::kVfh}, config);
  const std::vector<std::vector<int>> diagonal = {{5, 0, 0}, {0, 5, 0}, {0, 0, 5}};
  EXPECT_EQ(same.at(0).counts, diagonal);
  EXPECT_DOUBLE_EQ(same.at(0).meanDiagonal(), 100.0);
  EXPECT_NEAR(same.at(0).observationModel()[1][1], 6.0 / 8.0, 1e-12);  // (5 + 1) / (5 + 3)
  // Test views of plane and sphere swapped: every one lands in the other's column.
  const ShapeRenderer swapped({{1, 2}, {2, 1}, {3, 3}});
  const auto m = recognition::computeConfusion(
      db, swapped, {DescriptorType::kCvfh, DescriptorType::kEsf}, config);
  const std::vector<std::vector<int>> expected = {{0, 5, 0}, {5, 0, 0}, {0, 0, 5}};
  for (const auto& matrix : m) EXPECT_EQ(matrix.counts, expected);
  EXPECT_NEAR(m[0].meanDiagonal(), 100.0 / 3.0, 1e-12);

  recognition::writeConfusion(m[0], dir.path());
  const auto j = nlohmann::json::parse(readText(dir.path() / "confusion-cvfh.json"));
  EXPECT_EQ(j.at("counts"), nlohmann::json(expected));
  EXPECT_EQ(j.at("classes"), nlohmann::json({"Plane", "Sphere", "Cylinder"}));
  for (const char* key : {"descriptor", "percent", "noise", "resolution", "views_per_class"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(fs::exists(dir.path() / "confusion-cvfh.csv"));
  EXPECT_TRUE(fs::exists(dir.path() / "confusion-cvfh.png"));
  EXPECT_TRUE(fs::exists(dir.path() / "observation-cvfh.json"));
}

TEST(Recognition, DatabaseBuildResumesToTheSameBytes) {
  TempDir dir;
  const fs::path a = dir.path() / "a";
  recognition::buildDatabase(kIdentity, shapeConfig(), a);
  const std::string manifest = readText(a / "manifest.json");
  const std::string view = readText(a / "views" / "sphere-004.json");
  fs::remove(a / "manifest.json");
  fs::remove(a / "views" / "sphere-004.json");
  std::ofstream(a / "views" / "sphere-005.json.tmp-999") << "half";
  recognition::buildDatabase(kIdentity, shapeConfig(), a);
  EXPECT_EQ(readText(a / "manifest.json"), manifest);
  EXPECT_EQ(readText(a / "views" / "sphere-004.json"), view);
  EXPECT_FALSE(fs::exists(a / "views" / "sphere-005.json.tmp-999"));
  // One thread gives the same bytes as all of them.
  {
    core::ThreadLimit one(1);
    recognition::buildDatabase(kIdentity, shapeConfig(), dir.path() / "b");
  }
  EXPECT_EQ(readText(dir.path() / "b" / "manifest.json"), manifest);
  EXPECT_EQ(readText(dir.path() / "b" / "views" / "sphere-004.json"), view);
  EXPECT_EQ(readText(dir.path() / "b" / "views" / "cylinder-007.pcd"),
            readText(a / "views" / "cylinder-007.pcd"));
  // Other inputs into the same folder are refused.
  recognition::DatabaseConfig other = shapeConfig();
  other.distances_m = {3.0};
  EXPECT_THROW(recognition::buildDatabase(kIdentity, other, a), core::InputError);
}

// A database of two descriptors stores those two, equal to the full database's, reloads with
// them, and refuses the others by name wherever they are asked for.
TEST(Recognition, DatabaseOfSomeDescriptorsStoresOnlyThose) {
  TempDir dir;
  const auto full = recognition::buildDatabase(kIdentity, shapeConfig(), dir.path() / "full");
  recognition::DatabaseConfig config = shapeConfig();
  config.types = {DescriptorType::kOurCvfh, DescriptorType::kCvfh};  // any order
  recognition::buildDatabase(kIdentity, config, dir.path() / "some");
  const auto some = recognition::loadDatabase(dir.path() / "some");
  EXPECT_EQ(some.config.types,
            (std::vector<DescriptorType>{DescriptorType::kCvfh, DescriptorType::kOurCvfh}));
  ASSERT_EQ(some.views.size(), full.views.size());
  for (std::size_t i = 0; i < some.views.size(); ++i) {
    EXPECT_EQ(some.views[i].of(DescriptorType::kCvfh), full.views[i].of(DescriptorType::kCvfh));
    EXPECT_EQ(some.views[i].of(DescriptorType::kOurCvfh),
              full.views[i].of(DescriptorType::kOurCvfh));
    EXPECT_TRUE(some.views[i].of(DescriptorType::kEsf).empty());
  }
  const auto view =
      nlohmann::json::parse(readText(dir.path() / "some" / "views" / "sphere-004.json"));
  EXPECT_FALSE(view.at("descriptors").contains("esf"));
  EXPECT_FALSE(view.at("descriptors").contains("vfh"));
  // The full database's manifest does not name its types: its key and bytes stay as before.
  EXPECT_FALSE(nlohmann::json::parse(readText(dir.path() / "full" / "manifest.json"))
                   .at("inputs")
                   .at("config")
                   .contains("descriptor_types"));
  recognition::ConfusionConfig cc = recognition::confusionDefaults(some, 0.007);
  cc.views_per_class = 1;
  try {
    recognition::computeConfusion(some, kIdentity, {DescriptorType::kEsf}, cc);
    FAIL() << "ESF asked of a database without it";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no ESF descriptors (only cvfh, ourcvfh)"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("some"), std::string::npos) << e.what();
  }
  recognition::PipelineConfig pipeline;
  pipeline.descriptors = {DescriptorType::kVfh};
  EXPECT_THROW(recognition::recognizeScan(shape(1), some, pipeline, "scan"), core::InputError);
  // A manifest naming an unknown type is refused with the key.
  auto manifest = nlohmann::json::parse(readText(dir.path() / "some" / "manifest.json"));
  manifest["inputs"]["config"]["descriptor_types"] = {"cvfh", "sift"};
  std::ofstream(dir.path() / "some" / "manifest.json") << manifest.dump();
  try {
    recognition::loadDatabase(dir.path() / "some");
    FAIL() << "an unknown descriptor type was accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("descriptor_types: 'sift'"), std::string::npos)
        << e.what();
  }
}

// The views of several distances: one ring each, numbered after the ones before, each
// rendered at its own distance with a noise stream of its own.
TEST(Recognition, DatabaseHoldsARingOfViewsAtEachDistance) {
  class AtDistance final : public recognition::ViewRenderer {
   public:
    View render(int class_id, const Eigen::Vector3d&, double r,
                std::uint64_t stream) const override {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        streams_.insert(stream);
      }
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = Eigen::Vector3d(0, 0, r);
      return {shape(class_id), T};
    }
    std::string description() const override { return "shapes at a distance"; }
    std::size_t streams() const { return streams_.size(); }

   private:
    mutable std::mutex mutex_;
    mutable std::set<std::uint64_t> streams_;
  } renderer;
  TempDir dir;
  recognition::DatabaseConfig config = shapeConfig();
  config.distances_m = {2.0, 3.5};
  const auto db = recognition::buildDatabase(renderer, config, dir.path() / "db");
  const auto sphere = recognition::tessellatedSphere(0);
  ASSERT_EQ(db.views.size(), 3 * 2 * sphere.size());
  EXPECT_EQ(renderer.streams(), db.views.size());
  for (const auto& v : db.views) {
    const std::size_t ring = static_cast<std::size_t>(v.index) / sphere.size();
    ASSERT_LT(ring, 2u) << v.index;
    EXPECT_DOUBLE_EQ(v.distance_m, config.distances_m[ring]);
    EXPECT_DOUBLE_EQ(v.T_sensor_object.translation().z(), v.distance_m);
    EXPECT_EQ(v.direction, sphere[static_cast<std::size_t>(v.index) % sphere.size()]);
  }
  EXPECT_TRUE(fs::exists(dir.path() / "db" / "views" / "sphere-023.json"));
  const auto loaded = recognition::loadDatabase(dir.path() / "db");
  EXPECT_EQ(loaded.config.distances_m, config.distances_m);
  ASSERT_EQ(loaded.views.size(), db.views.size());
  EXPECT_DOUBLE_EQ(loaded.views.back().distance_m, 3.5);
  // A manifest from before several distances names its one distance "distance_m".
  const fs::path manifest = dir.path() / "db" / "manifest.json";
  auto j = nlohmann::json::parse(readText(manifest));
  j["inputs"]["config"].erase("distances_m");
  j["inputs"]["config"]["distance_m"] = 2.75;
  std::ofstream(manifest) << j.dump();
  EXPECT_EQ(recognition::loadDatabase(dir.path() / "db").config.distances_m,
            std::vector<double>{2.75});
  j["inputs"]["config"]["distances_m"] = nlohmann::json::array();
  std::ofstream(manifest) << j.dump();
  EXPECT_THROW(recognition::loadDatabase(dir.path() / "db"), core::InputError);
}

TEST(Recognition, BadInputsGiveClearErrors) {
  EXPECT_THROW(recognition::preprocess({}), core::InputError);
  recognition::Points nan = shape(1);
  nan[17].y() = std::nanf("");
  try {
    recognition::preprocess(nan, {}, "scan.pcd");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scan.pcd"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("point 17"), std::string::npos) << e.what();
  }

  TempDir dir;
  const fs::path db = dir.path() / "db";
  recognition::buildDatabase(kIdentity, shapeConfig(), db);
  // A view whose CVFH histogram has the wrong length: descriptor type mismatch.
  const std::string good = readText(db / "views" / "plane-002.json");
  auto j = nlohmann::json::parse(good);
  j["descriptors"]["cvfh"][0] = std::vector<float>(640, 1.0f);
  std::ofstream(db / "views" / "plane-002.json") << j.dump();
  try {
    recognition::loadDatabase(db);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plane-002.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mismatch"), std::string::npos) << e.what();
  }
  std::ofstream(db / "views" / "plane-002.json") << good;
  // A database missing a class.
  auto m = nlohmann::json::parse(readText(db / "manifest.json"));
  nlohmann::json kept = nlohmann::json::array();
  for (const auto& v : m["views"])
    if (v.get<std::string>().find("sphere") == std::string::npos) kept.push_back(v);
  m["views"] = kept;
  std::ofstream(db / "manifest.json") << m.dump();
  try {
    recognition::loadDatabase(db);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no view of class 2"), std::string::npos) << e.what();
  }
}

TEST(Recognition, CommandLineRefusesACorruptDatabaseAndWritesNothing) {
  TempDir dir;
  const fs::path db = dir.path() / "db";
  recognition::buildDatabase(kIdentity, shapeConfig(), db);
  std::ofstream(db / "views" / "cylinder-003.pcd") << "garbage, not a point cloud";
  // Another resolution makes confusion read every stored view again.
  const auto r = runPipescan("confusion --db " + db.string() + " --out " +
                             (dir.path() / "out").string() + " --views 2 --resolution 0.008 " +
                             "--mode ideal --quiet --models " + (sourceDir() / "models").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("cylinder-003.pcd"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "out"));
  const auto missing = runPipescan("confusion --db " + (dir.path() / "nothing").string() +
                                   " --out " + (dir.path() / "out").string() + " --quiet");
  EXPECT_EQ(missing.exit_code, 2);
  // Checked where it is given, so the line names the option.
  EXPECT_NE(missing.err.find("--db: " + (dir.path() / "nothing").string() + ": folder not found"),
            std::string::npos)
      << missing.err;
}

}  // namespace
}  // namespace pipescan::test
