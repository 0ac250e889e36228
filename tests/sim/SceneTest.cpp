#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <atomic>
#include <set>

#include "../TestUtil.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/models/Builtin.hpp"
#include "pipescan/sim/scene/RandomScene.hpp"
#include "pipescan/sim/scene/RayScene.hpp"
#include "pipescan/sim/scene/Scene.hpp"
#include "pipescan/sim/scene/SceneExport.hpp"

namespace pipescan::test {
namespace {

std::filesystem::path modelsDir() {
  return sourceDir() / "models";
}
std::filesystem::path testStructure() {
  return sourceDir() / "scenes" / "test-structure.yaml";
}

sim::Scene parse(const std::string& text) {
  sim::ModelLibrary library(modelsDir());
  return sim::parseScene(text, "case.yaml", library);
}

// The reason a scene is rejected, with its file and line.
std::string rejection(const std::string& text) {
  try {
    parse(text);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "accepted";
}

const char* kTwoElbows =
    "objects:\n"
    "  - {id: a, model: elbow, position: [0, 0, 1]}\n"
    "  - {id: b, model: elbow, position: [0.5, 0, 1], rotation_deg: [0, 0, 180]}\n";

TEST(Scene, TestStructureHasThirteenObjectsAllClassesAndAllGroups) {
  const auto scene = sim::loadScene(testStructure(), modelsDir());
  ASSERT_EQ(scene.objects.size(), 13u);
  std::set<int> classes;
  std::set<sim::Connectivity> groups;
  for (const auto& t : sim::objectTruth(scene)) {
    classes.insert(t.class_id);
    groups.insert(t.group);
  }
  EXPECT_EQ(classes.size(), 6u);
  EXPECT_EQ(groups.size(), 4u);
  const Eigen::Vector3d size = scene.structureBounds().sizes();
  EXPECT_NEAR(size.x(), 1.4, 0.15);
  EXPECT_NEAR(size.y(), 1.4, 0.15);
  EXPECT_NEAR(size.z(), 1.2, 0.1);
  EXPECT_NEAR(scene.structureBounds().min().z(), 0.0, 1e-9);  // it stands on the floor
}

TEST(Scene, ConnectivityFollowsAlgorithm5) {
  const auto truth = sim::objectTruth(sim::loadScene(testStructure(), modelsDir()));
  for (const auto& t : truth) {
    switch (t.class_id) {
      case 2:
        EXPECT_EQ(t.group, sim::Connectivity::kTwoOrthogonal) << t.id;
        break;
      case 1:
      case 5:
        EXPECT_EQ(t.group, sim::Connectivity::kTwoCollinear) << t.id;
        break;
      case 3:
      case 6:
        EXPECT_EQ(t.group, sim::Connectivity::kThreePipes) << t.id;
        break;
      case 4:
        EXPECT_EQ(t.connected_pipes, 1) << t.id;
        break;
    }
  }
}

TEST(Scene, AttachPlacesPortFacingThroughPipeOfGivenLength) {
  const auto scene = parse(
      "objects:\n"
      "  - {id: a, model: elbow, position: [0, 0, 1]}\n"
      "  - {id: v, model: ball-valve, attach: {port: b, to: a.a, pipe_length: 0.3}}\n");
  ASSERT_EQ(scene.pipes.size(), 1u);
  const auto& pipe = scene.pipes[0];
  EXPECT_NEAR(pipe.length(), 0.3, 1e-9);
  const auto& v = scene.objects[1];
  EXPECT_LT((v.portPosition(1) - pipe.end_m).norm(), 1e-9);
  EXPECT_LT((v.portAxis(1) + scene.objects[0].portAxis(0)).norm(), 1e-9);
  // Kept upright: the valve's lever (model +z) still points up.
  EXPECT_GT((v.T_world_object.linear() * Eigen::Vector3d::UnitZ()).z(), 0.999);
}

TEST(Scene, InvalidScenesAreRejectedWithFileLineAndReason) {
  const std::string base = kTwoElbows;
  EXPECT_NE(rejection("objects:\n  - {id: a, model: gate-valve, position: [0, 0, 1]}\n")
                .find("case.yaml:2: unknown model 'gate-valve'"),
            std::string::npos);
  EXPECT_NE(rejection(base + "pipes:\n  - {from: a.a, to: b.a}\n  - {from: a.a, length: 0.2}\n")
                .find("case.yaml:6: port a.a is used twice"),
            std::string::npos);
  EXPECT_NE(rejection(base + "pipes:\n  - {from: a.a, to: b.b}\n").find("not collinear and facing"),
            std::string::npos);
  EXPECT_NE(rejection("objects:\n  - {id: a, model: elbow, position: [0, 0, 1]}\n"
                      "  - {id: b, model: elbow, position: [0.05, 0, 1]}\n")
                .find("case.yaml:3: object 'b' overlaps object 'a'"),
            std::string::npos);
  EXPECT_NE(rejection("objects:\n  - {id: a, model: elbow, position: [.nan, 0, 1]}\n")
                .find("not a finite number"),
            std::string::npos);
  EXPECT_NE(
      rejection(base + "pipes:\n  - {from: a.b, length: 0}\n").find("length must be positive"),
      std::string::npos);
  EXPECT_NE(rejection("objects:\n  - {id: a, model: elbow, position: [0, 0, 1],\n"
                      "     attach: {port: a, to: a.b, pipe_length: 0.1}}\n")
                .find("not both"),
            std::string::npos);
  EXPECT_NE(rejection("objects:\n  - {id: a, model: elbow, position: [9, 0, 1]}\n")
                .find("case.yaml:2: object 'a' is outside the tank"),
            std::string::npos);
  EXPECT_NE(rejection(base + "pipes:\n  - {from: a.b, length: 5}\n").find("outside the tank"),
            std::string::npos);
  EXPECT_NE(rejection(base + "colour: red\n").find("unknown key 'colour'"), std::string::npos);
  EXPECT_NE(
      rejection("objects:\n  - {id: a, model: elbow, position: [0, 0, 1]}\n"
                "  - {id: c, model: elbow, position: [0.3, 0.3, 1], rotation_deg: [0, 0, 180]}\n"
                "pipes:\n  - {from: a.b, length: 0.5}\n  - {from: c.a, length: 0.5}\n")
          .find("case.yaml:6: pipe 'pipe2' crosses pipe 'pipe1'"),
      std::string::npos);
}

TEST(Scene, WaterScatteringIsReadAndBadValuesAreRejectedWithTheirLine) {
  const std::string base = kTwoElbows;
  const auto scene = parse(base +
                           "water:\n  attenuation_per_m: 0.4\n  scattering_per_m: 0.22\n"
                           "  forward_scatter_deg: 3\n  particles_per_litre: 2\n"
                           "  particle_diameter_mm: 0.8\n");
  EXPECT_EQ(scene.water.scattering_per_m, 0.22);
  EXPECT_NEAR(scene.water.forward_scatter_rad, 3 * M_PI / 180, 1e-15);
  EXPECT_EQ(scene.water.particles_per_m3, 2000);
  EXPECT_NEAR(scene.water.particle_diameter_m, 0.8e-3, 1e-15);
  EXPECT_TRUE(scene.water.scatters());
  EXPECT_FALSE(parse(base).water.scatters());  // off by default
  // b is part of c: more scattering than attenuation is an error, named at its line.
  EXPECT_NE(rejection(base + "water:\n  attenuation_per_m: 0.2\n  scattering_per_m: 0.3\n")
                .find("case.yaml:6: scattering_per_m (0.3) must not exceed attenuation_per_m"),
            std::string::npos);
  EXPECT_NE(rejection(base + "water:\n  scattering_asymmetry: 1\n").find("case.yaml:5:"),
            std::string::npos);
  EXPECT_NE(rejection(base + "water:\n  particles_per_litre: -1\n").find("must not be negative"),
            std::string::npos);
  EXPECT_NE(rejection(base + "water:\n  particles_per_litre: 1e9\n").find("at most 1000"),
            std::string::npos);
  EXPECT_NE(rejection(base + "water:\n  forward_scatter_deg: 60\n").find("at most 45"),
            std::string::npos);
  EXPECT_NE(rejection(base + "water:\n  turbidity: 3\n").find("unknown key 'turbidity'"),
            std::string::npos);
}

TEST(Scene, DiameterMismatchIsRejected) {
  TempDir dir;
  // The elbow's mesh with a sidecar saying its ports take 50 mm pipes.
  const auto sidecar = dir.path() / "elbow50.yaml";
  core::writeFileAtomic(
      sidecar,
      "class_id: 2\nports:\n"
      "  - {name: a, position: [0.084, 0, 0], axis: [1, 0, 0], pipe_diameter: 0.05}\n");
  const auto scene_file = dir.path() / "s.yaml";
  core::writeFileAtomic(scene_file,
                        "objects:\n  - {id: a, file: " + (modelsDir() / "elbow.glb").string() +
                            ", sidecar: elbow50.yaml, position: [0, 0, 1]}\n"
                            "pipes:\n  - {from: a.a, length: 0.3}\n");
  try {
    sim::loadScene(scene_file, modelsDir());
    FAIL() << "accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.yaml:4: diameter mismatch"), std::string::npos)
        << e.what();
  }
}

TEST(Scene, RandomStructuresValidateAndReproduceByteForByte) {
  std::atomic<int> bad{0};
  core::parallelFor(200, [&](std::size_t i) {
    const std::uint64_t seed = i + 1;
    const sim::RandomSceneConfig config;
    const std::string a = sim::randomSceneYaml(seed, config, modelsDir());
    const std::string b = sim::randomSceneYaml(seed, config, modelsDir());
    if (a != b) ++bad;
    const sim::Scene scene = parse(a);  // throws if invalid
    const Eigen::Vector3d size = scene.structureBounds().sizes();
    if (static_cast<int>(scene.objects.size()) != config.objects || size.x() > 1.4 + 1e-9 ||
        size.y() > 1.4 + 1e-9 || size.z() > 1.2 + 1e-9)
      ++bad;
  });
  EXPECT_EQ(bad.load(), 0);
  EXPECT_NE(sim::randomSceneYaml(1, {}, modelsDir()), sim::randomSceneYaml(2, {}, modelsDir()));
}

TEST(RayScene, RayAtObjectReturnsItsClassAndInstanceAndAtPipeThePipes) {
  const auto scene = sim::loadScene(testStructure(), modelsDir());
  const sim::RayScene rays(scene);
  // Straight down onto the butterfly valve's handle hub, then onto a pipe of the loop.
  const auto& butterfly = scene.objects[6];
  ASSERT_EQ(butterfly.id, "butterfly-e");
  const Eigen::Vector3d above = butterfly.T_world_object.translation() + Eigen::Vector3d(0, 0, 1);
  const auto hit = rays.intersect(above, -Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(hit.hit);
  EXPECT_EQ(hit.label, 5u);
  EXPECT_EQ(hit.instance, static_cast<unsigned>(butterfly.instance));
  EXPECT_NEAR(hit.point_m.z(), butterfly.T_world_object.translation().z() + 0.227, 1e-4);
  EXPECT_GT(hit.normal.z(), 0.999);

  const auto& pipe = scene.pipes[2];  // tee-s.b to elbow-se.b, along x at y = -0.6
  const Eigen::Vector3d mid = 0.5 * (pipe.start_m + pipe.end_m) + Eigen::Vector3d(0.03, 0, 0);
  const auto on_pipe = rays.intersect(mid + Eigen::Vector3d(0, -2, 0), Eigen::Vector3d::UnitY());
  ASSERT_TRUE(on_pipe.hit);
  EXPECT_EQ(on_pipe.label, core::kLabelPipe);
  EXPECT_EQ(on_pipe.instance, static_cast<unsigned>(pipe.instance));
  EXPECT_NEAR(on_pipe.point_m.y(), -0.6 - 0.032, 2e-4);  // the facet error at most
  // Horizontally out to the tank wall, down to the floor.
  EXPECT_EQ(rays.intersect({0, 0, 3}, {1, 0, 0}).label, core::kLabelWall);
  const auto floor = rays.intersect({2, 2, 3}, {0, 0, -1});
  EXPECT_EQ(floor.label, core::kLabelFloor);
  EXPECT_NEAR(floor.distance_m, 3.0, 1e-5);
  EXPECT_TRUE(rays.occluded({2, 2, 3}, {0, 0, -1}, 0.0, 3.5));
  EXPECT_FALSE(rays.occluded({2, 2, 3}, {0, 0, -1}, 0.0, 2.5));
}

TEST(SceneExport, GltfReimportedWithAssimpKeepsTriangleCount) {
  TempDir dir;
  const auto scene = sim::loadScene(testStructure(), modelsDir());
  const auto glb = dir.path() / "scene.glb";
  sim::exportSceneGlb(scene, glb);
  std::size_t expected = 0;
  for (const auto& o : scene.objects) expected += o.model->mesh.triangles.size();
  Assimp::Importer importer;
  const aiScene* s = importer.ReadFile(glb.string(), aiProcess_Triangulate);
  ASSERT_NE(s, nullptr) << importer.GetErrorString();
  std::size_t triangles = 0;
  for (unsigned m = 0; m < s->mNumMeshes; ++m) triangles += s->mMeshes[m]->mNumFaces;
  // Objects, pipes and supports (capped cylinders), the floor (2) and four walls (8).
  for (const auto& p : scene.pipes)
    expected += models::pipeMesh(p.length(), p.diameter_m).triangles.size();
  for (const auto& p : scene.supports)
    expected += models::pipeMesh(p.height_m, p.diameter_m).triangles.size();
  EXPECT_EQ(triangles, expected + 2 + 8);
  EXPECT_EQ(s->mNumMeshes, scene.objects.size() + scene.pipes.size() + scene.supports.size() + 2);
}

TEST(SceneRender, PictureShowsTheStructure) {
  const auto scene = sim::loadScene(testStructure(), modelsDir());
  sim::RenderConfig config;
  config.width_px = 320;
  config.height_px = 240;
  const auto image = sim::renderScene(scene, sim::defaultSceneView(scene, 4.0 / 3.0), config);
  EXPECT_GT(image.distinctColors(), 50u);
  // Pixels of a class colour's hue must be present: the butterfly valve's blue dominates some.
  int bluish = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const auto c = image.at(x, y);
      bluish += c[2] > 100 && c[0] < 40 && c[1] < 130;
    }
  EXPECT_GT(bluish, 30);
}

}  // namespace
}  // namespace pipescan::test
