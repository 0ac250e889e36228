#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <cmath>
#include <fstream>

#include "../TestUtil.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/models/Builtin.hpp"
#include "pipescan/models/ModelFile.hpp"

namespace pipescan::test {
namespace {

// Re-exports a glTF file through assimp as STL in millimetres (and the file's Y-up axes),
// as a CAD package would hand it over.
void exportStlMillimetres(const std::filesystem::path& glb, const std::filesystem::path& stl,
                          bool poison_with_nan = false) {
  Assimp::Importer importer;
  ASSERT_NE(importer.ReadFile(glb.string(), 0), nullptr);
  aiScene* scene = importer.GetOrphanedScene();
  // The glTF extras come in as node metadata, which assimp's scene copy cannot duplicate.
  delete scene->mRootNode->mMetaData;
  scene->mRootNode->mMetaData = nullptr;
  for (unsigned c = 0; c < scene->mRootNode->mNumChildren; ++c) {
    delete scene->mRootNode->mChildren[c]->mMetaData;
    scene->mRootNode->mChildren[c]->mMetaData = nullptr;
  }
  for (unsigned m = 0; m < scene->mNumMeshes; ++m)
    for (unsigned v = 0; v < scene->mMeshes[m]->mNumVertices; ++v)
      scene->mMeshes[m]->mVertices[v] *= 1000.0f;
  if (poison_with_nan) scene->mMeshes[0]->mVertices[5].x = std::nanf("");
  Assimp::Exporter exporter;
  // Binary STL keeps the float bits, NaN included (text formats would read it back as 0).
  ASSERT_EQ(exporter.Export(scene, poison_with_nan ? "stlb" : "stl", stl.string()), AI_SUCCESS);
  delete scene;
}

std::string expectInputError(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

class ModelFile : public ::testing::Test {
 protected:
  TempDir dir;
  models::Model elbow = models::buildBuiltin(models::kElbow);
  std::filesystem::path glb = dir.path() / "elbow.glb";
  void SetUp() override { models::writeModelGlb(elbow, glb); }
};

TEST_F(ModelFile, GlbRoundTripThroughAssimpKeepsVerticesBoundsAndPorts) {
  const auto loaded = models::loadModel(glb);
  EXPECT_EQ(loaded.class_id, models::kElbow);
  EXPECT_EQ(loaded.name, "Elbow");
  EXPECT_EQ(loaded.mesh.vertices.size(), elbow.mesh.vertices.size());
  EXPECT_EQ(loaded.mesh.triangles.size(), elbow.mesh.triangles.size());
  const auto a = models::bounds(elbow.mesh), b = models::bounds(loaded.mesh);
  EXPECT_LT((a.min - b.min).norm(), 1e-6);
  EXPECT_LT((a.max - b.max).norm(), 1e-6);
  ASSERT_EQ(loaded.ports.size(), elbow.ports.size());
  for (std::size_t i = 0; i < elbow.ports.size(); ++i) {
    EXPECT_LT((loaded.ports[i].position_m - elbow.ports[i].position_m).norm(), 1e-6);
    EXPECT_LT((loaded.ports[i].axis - elbow.ports[i].axis).norm(), 1e-9);
  }
  EXPECT_TRUE(models::analyze(loaded.mesh).orientedOutward());
}

TEST_F(ModelFile, MillimetreStlWithSidecarLoadsAtMetreSize) {
  const auto stl = dir.path() / "elbow-mm.stl";
  exportStlMillimetres(glb, stl);
  // The STL holds glTF's Y-up axes: port b (+y in pipescan) is +z there... and 84 mm out.
  const auto sidecar = dir.path() / "elbow-mm.yaml";
  core::writeFileAtomic(
      sidecar,
      "class_id: 2\n"
      "name: Vendor-Elbow\n"
      "unit_scale: 0.001\n"
      "up_axis: y\n"
      "ports:\n"
      "  - {name: a, position: [84, 0, 0], axis: [1, 0, 0], pipe_diameter: 64}\n"
      "  - {name: b, position: [0, 0, -84], axis: [0, 0, -1], pipe_diameter: 64}\n");
  const auto loaded = models::loadModel(stl, sidecar);
  EXPECT_EQ(loaded.name, "Vendor-Elbow");
  const auto a = models::bounds(elbow.mesh), b = models::bounds(loaded.mesh);
  EXPECT_LT((a.min - b.min).norm(), 1e-6);
  EXPECT_LT((a.max - b.max).norm(), 1e-6);
  // Welding restores the shared vertices that STL repeats per facet.
  EXPECT_EQ(loaded.mesh.vertices.size(), elbow.mesh.vertices.size());
  EXPECT_TRUE(models::analyze(loaded.mesh).watertight());
  ASSERT_EQ(loaded.ports.size(), 2u);
  EXPECT_NEAR(loaded.ports[1].position_m.y(), 0.084, 1e-9);
  EXPECT_NEAR(loaded.ports[1].pipe_diameter_m, 0.064, 1e-12);
}

TEST_F(ModelFile, BadInputsAreRejectedWithAReason) {
  const auto stl = dir.path() / "e.stl";
  exportStlMillimetres(glb, stl);
  auto sidecar = [&](const std::string& text) {
    const auto p = dir.path() / "s.yaml";
    core::writeFileAtomic(p, text);
    return p;
  };
  EXPECT_NE(
      expectInputError([&] { models::loadModel(dir.path() / "missing.stl"); }).find("not found"),
      std::string::npos);
  EXPECT_NE(expectInputError([&] { models::loadModel(stl); }).find("no class id"),
            std::string::npos);
  EXPECT_NE(expectInputError([&] {
              models::loadModel(stl, sidecar("class_id: 42\n"));
            }).find("unknown class id 42"),
            std::string::npos);
  const std::string off_mesh = expectInputError([&] {
    models::loadModel(stl, sidecar("class_id: 2\nunit_scale: 0.001\nports:\n"
                                   "  - {name: a, position: [500, 0, 0], axis: [1, 0, 0], "
                                   "pipe_diameter: 64}\n"));
  });
  EXPECT_NE(off_mesh.find("not on the mesh"), std::string::npos) << off_mesh;
  const std::string inward = expectInputError([&] {
    models::loadModel(stl, sidecar("class_id: 2\nunit_scale: 0.001\nup_axis: y\nports:\n"
                                   "  - {name: a, position: [84, 0, 0], axis: [-1, 0, 0], "
                                   "pipe_diameter: 64}\n"));
  });
  EXPECT_NE(inward.find("does not point out"), std::string::npos) << inward;
  const std::string line =
      expectInputError([&] { models::loadModel(stl, sidecar("class_id: 2\nunit_scale: -1\n")); });
  EXPECT_NE(line.find("s.yaml:2:"), std::string::npos) << line;

  const auto nan_stl = dir.path() / "nan.stl";
  exportStlMillimetres(glb, nan_stl, true);
  const std::string nan =
      expectInputError([&] { models::loadModel(nan_stl, sidecar("class_id: 2\n")); });
  EXPECT_NE(nan.find("nan.stl: mesh has a NaN"), std::string::npos) << nan;

  const auto flat = dir.path() / "flat.obj";
  core::writeFileAtomic(flat, "v 0 0 0\nv 1 0 0\nf 1 2 1\n");
  const std::string f =
      expectInputError([&] { models::loadModel(flat, sidecar("class_id: 2\n")); });
  EXPECT_NE(f.find("flat.obj"), std::string::npos) << f;

  const auto empty = dir.path() / "empty.obj";
  core::writeFileAtomic(empty, "# nothing\n");
  const std::string e =
      expectInputError([&] { models::loadModel(empty, sidecar("class_id: 2\n")); });
  EXPECT_NE(e.find("empty.obj"), std::string::npos) << e;
}

TEST_F(ModelFile, CheckCommandPrintsReportAndRejectsBadModelWithExit2) {
  const auto ok = runPipescan("models check " + glb.string());
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("watertight:   yes"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("122.50 x 122.50 x 77.00 mm"), std::string::npos) << ok.out;
  const auto sidecar = dir.path() / "bad.yaml";
  core::writeFileAtomic(sidecar, "class_id: 0\n");
  const auto bad = runPipescan("models check " + glb.string() + " --sidecar " + sidecar.string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.yaml:1: unknown class id 0"), std::string::npos) << bad.err;
}

TEST_F(ModelFile, GenerateWritesModelsCatalogAndPreviews) {
  const auto out = dir.path() / "gen";
  const auto r = runPipescan("models generate --quiet --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& info : models::builtinModels()) {
    EXPECT_TRUE(std::filesystem::exists(out / (std::string(info.slug) + ".glb")));
    EXPECT_GT(std::filesystem::file_size(out / (std::string(info.slug) + ".png")), 1000u);
  }
  EXPECT_TRUE(std::filesystem::exists(out / "catalog.json"));
  for (const auto& e : std::filesystem::directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace pipescan::test
