#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>

#include "../TestUtil.hpp"
#include "pipescan/models/Builtin.hpp"
#include "pipescan/models/Catalog.hpp"

namespace pipescan::test {
namespace {

class BuiltinModel : public ::testing::TestWithParam<int> {
 protected:
  models::Model model = models::buildBuiltin(GetParam());
  models::BuiltinInfo info = *models::findBuiltin(GetParam());
};

TEST_P(BuiltinModel, BoundingBoxMatchesTable1WithinOneMillimetre) {
  // Axis assignment is ours (models/README.md); compare the sorted extents.
  Eigen::Vector3d size = models::bounds(model.mesh).size() * 1e3;
  Eigen::Vector3d table = info.table1_size_mm;
  std::sort(size.data(), size.data() + 3);
  std::sort(table.data(), table.data() + 3);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(size[i], table[i], 1.0) << info.name;
}

TEST_P(BuiltinModel, EveryEdgeSharedByTwoTrianglesAndVolumePositive) {
  const auto r = models::analyze(model.mesh);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.non_manifold_edges, 0u);
  EXPECT_EQ(r.misoriented_edges, 0u);
  EXPECT_EQ(r.degenerate_triangles, 0u);
  EXPECT_GT(r.signed_volume_m3, 0.0);
}

TEST_P(BuiltinModel, PortsLieOnSocketEndFacesAndPointOut) {
  for (const auto& port : model.ports) {
    const auto c = models::closestPoint(model.mesh, port.position_m);
    EXPECT_LT(c.distance, 1e-6) << port.name;
    // The nearest facet is the flat end face, whose normal is the port's axis.
    EXPECT_GT(models::triangleNormal(model.mesh, c.triangle).dot(port.axis), 0.999) << port.name;
    EXPECT_LT(models::windingNumber(model.mesh, port.position_m + 0.002 * port.axis), 0.5);
    EXPECT_GT(models::windingNumber(model.mesh, port.position_m - 0.002 * port.axis), 0.5);
    EXPECT_DOUBLE_EQ(port.pipe_diameter_m, models::kPipeDiameterM);
  }
}

TEST_P(BuiltinModel, PortCountAndGeometryAsInTable1) {
  // Table 1 / issue: 1 and 5 two collinear; 2 two orthogonal; 3 and 6 two collinear plus one
  // orthogonal; 4 a single port.
  const auto& p = model.ports;
  auto collinear = [](const models::Port& a, const models::Port& b) {
    const Eigen::Vector3d d = (b.position_m - a.position_m).normalized();
    return a.axis.dot(b.axis) < -0.9999 && std::abs(d.dot(b.axis)) > 0.9999;
  };
  auto orthogonal = [](const models::Port& a, const models::Port& b) {
    return std::abs(a.axis.dot(b.axis)) < 1e-9;
  };
  switch (GetParam()) {
    case models::kBallValve:
    case models::kButterflyValve:
      ASSERT_EQ(p.size(), 2u);
      EXPECT_TRUE(collinear(p[0], p[1]));
      break;
    case models::kElbow:
      ASSERT_EQ(p.size(), 2u);
      EXPECT_TRUE(orthogonal(p[0], p[1]));
      break;
    case models::kRTee:
    case models::kThreeWayBallValve:
      ASSERT_EQ(p.size(), 3u);
      EXPECT_TRUE(collinear(p[0], p[1]));
      EXPECT_TRUE(orthogonal(p[0], p[2]));
      EXPECT_TRUE(orthogonal(p[1], p[2]));
      break;
    case models::kRSocket:
      ASSERT_EQ(p.size(), 1u);
      break;
  }
  // Axes of connected ports meet at the model origin (the object position of Algorithm 2).
  if (p.size() >= 2) {
    for (const auto& port : p) {
      EXPECT_LT(port.position_m.cross(port.axis).norm(), 1e-9) << port.name;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Table1, BuiltinModel, ::testing::Range(1, 7));

TEST(BuiltinCatalog, RegenerationIsByteIdenticalToCommittedFiles) {
  TempDir dir;
  models::generateBuiltinCatalog(dir.path());
  const auto committed = sourceDir() / "models";
  for (const auto& info : models::builtinModels()) {
    const std::string file = std::string(info.slug) + ".glb";
    EXPECT_EQ(readText(dir.path() / file), readText(committed / file))
        << file << " differs: run 'pipescan models generate --out models'";
  }
  EXPECT_EQ(readText(dir.path() / "catalog.json"), readText(committed / "catalog.json"));
}

TEST(BuiltinCatalog, CommittedCatalogListsTheSixModels) {
  const auto entries = models::readCatalog(sourceDir() / "models");
  ASSERT_EQ(entries.size(), 6u);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    EXPECT_EQ(entries[i].class_id, int(i) + 1);
    EXPECT_EQ(entries[i].slug, models::builtinModels()[i].slug);
    // The box read back is the mesh's, to the catalog's micrometre rounding.
    const auto b = models::bounds(models::buildBuiltin(entries[i].class_id).mesh);
    EXPECT_LT((entries[i].bounds_center_m - b.center()).norm(), 1e-6) << entries[i].slug;
    EXPECT_LT((entries[i].size_m - b.size()).norm(), 1e-6) << entries[i].slug;
  }
}

TEST(Pipe, IsClosedCylinderOfGivenSize) {
  const auto mesh = models::pipeMesh(1.0);
  const auto b = models::bounds(mesh);
  EXPECT_NEAR(b.size().x(), 1.0, 1e-6);
  EXPECT_NEAR(b.size().y(), models::kPipeDiameterM, 1e-6);
  EXPECT_NEAR(b.size().z(), models::kPipeDiameterM, 1e-6);
  EXPECT_TRUE(models::analyze(mesh).orientedOutward());
}

}  // namespace
}  // namespace pipescan::test
