#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "pipescan/core/Random.hpp"
#include "pipescan/models/Primitives.hpp"

namespace pipescan::test {
namespace {

using models::kDefaultChordErrorM;

TEST(Primitives, CircleSegmentsBoundChordalError) {
  for (double r_mm = 0.5; r_mm <= 400.0; r_mm *= 1.07) {
    const double r = r_mm * 1e-3;
    const int n = models::circleSegments(r, kDefaultChordErrorM);
    EXPECT_EQ(n % 4, 0);
    EXPECT_LE(r * (1.0 - std::cos(M_PI / n)), 0.0005) << "r = " << r_mm << " mm";
  }
}

// Samples the analytic surface and measures the distance to the facets: the chordal error
// the scanner would see, which the issue bounds by 0.5 mm.
TEST(Primitives, RevolvedSphereStaysWithinChordalError) {
  const double r = 0.06;
  models::Profile sphere;
  sphere.to(-r, 0).arc(0, 0, r, 0.0);
  const auto mesh = models::revolve(sphere, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  core::Rng rng(3);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    Eigen::Vector3d d(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Vector3d p = r * d.normalized();
    worst = std::max(worst, models::closestPoint(mesh, p).distance);
  }
  EXPECT_LE(worst, 0.0005);
  EXPECT_GT(worst, 0.0);  // faceted, not a degenerate comparison

  const auto report = models::analyze(mesh);
  EXPECT_TRUE(report.orientedOutward());
  const double volume = 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(report.signed_volume_m3, volume, 0.02 * volume);
}

TEST(Primitives, TorusBendIsClosedWithAnalyticVolume) {
  const double R = 0.04, r = 0.035, angle = M_PI / 2;
  const auto mesh = models::torusBend(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                      Eigen::Vector3d::UnitY(), R, r, angle);
  const auto report = models::analyze(mesh);
  EXPECT_TRUE(report.orientedOutward());
  EXPECT_EQ(report.degenerate_triangles, 0u);
  // Pappus: V = (pi r^2) (R angle); facets lose at most a few per cent.
  const double volume = M_PI * r * r * R * angle;
  EXPECT_NEAR(report.signed_volume_m3, volume, 0.02 * volume);
}

TEST(Primitives, BoxIsOutwardWithExactVolume) {
  const auto mesh = models::box({0, 0, 0}, {0.1, 0.2, 0.3});
  const auto report = models::analyze(mesh);
  EXPECT_TRUE(report.orientedOutward());
  EXPECT_NEAR(report.signed_volume_m3, 0.006, 1e-9);
}

TEST(Mesh, AnalyzeDetectsHoleAndFlippedTriangle) {
  auto mesh = models::box({0, 0, 0}, {1, 1, 1});
  auto holed = mesh;
  holed.triangles.pop_back();
  EXPECT_FALSE(models::analyze(holed).watertight());
  EXPECT_EQ(models::analyze(holed).boundary_edges, 3u);
  auto flipped = mesh;
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  const auto r = models::analyze(flipped);
  EXPECT_TRUE(r.watertight());
  EXPECT_GT(r.misoriented_edges, 0u);
  EXPECT_FALSE(r.orientedOutward());
}

TEST(Mesh, WindingNumberInsideOutside) {
  const auto mesh = models::box({0, 0, 0}, {1, 1, 1});
  EXPECT_NEAR(models::windingNumber(mesh, {0.5, 0.5, 0.5}), 1.0, 1e-9);
  EXPECT_NEAR(models::windingNumber(mesh, {1.5, 0.5, 0.5}), 0.0, 1e-9);
}

// Smooth shading normals: on a capped cylinder the side's corners share their normals with
// the side's other facets and so point exactly away from the axis (the angle-weighted mean of
// symmetric facet normals, however each quad was split); the caps, 90 degrees away (beyond the
// 30-degree crease), keep the axis's. Facet normals are off by up to half a facet's angle, which is
// what the smoothing removes.
TEST(Primitives, CornerNormalsOfACylinderAreRadialOnTheSideAndAxialOnTheCaps) {
  const double r = 0.032, h = 0.2;
  models::Profile section;
  section.to(0, 0).to(0, r).to(h, r).to(h, 0);
  const auto mesh = models::revolve(section, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  const auto normals = models::cornerNormals(mesh, 30.0 * M_PI / 180.0);
  ASSERT_EQ(normals.size(), 3 * mesh.triangles.size());
  double side_worst = 0, cap_worst = 0, facet_worst = 0;
  int side = 0, cap = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3d facet = models::triangleNormal(mesh, t);
    const bool on_cap = std::abs(facet.x()) > 0.9;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d v = mesh.vertices[mesh.triangles[t][k]].cast<double>();
      const Eigen::Vector3d n = normals[3 * t + k].cast<double>();
      EXPECT_NEAR(n.norm(), 1.0, 1e-6);
      EXPECT_GT(n.dot(facet), 0.9);  // on the facet's own side
      if (on_cap) {
        cap_worst = std::max(cap_worst, (n - facet).norm());
        ++cap;
      } else {
        const Eigen::Vector3d radial = Eigen::Vector3d(0, v.y(), v.z()).normalized();
        side_worst = std::max(side_worst, (n - radial).norm());
        facet_worst = std::max(facet_worst, (facet - radial).norm());
        ++side;
      }
    }
  }
  EXPECT_GT(side, 0);
  EXPECT_GT(cap, 0);
  EXPECT_LT(side_worst, 1e-5);  // float storage
  EXPECT_LT(cap_worst, 1e-6);
  EXPECT_GT(facet_worst, 0.05);  // the facets were visibly off (half a 12.9-degree facet)
}

TEST(Primitives, CornerNormalsWeldRepeatedVerticesAndKeepACubesEdgesSharp) {
  // A cube whose faces each have their own vertices (as an STL has): welded by position, and
  // every corner keeps its face's normal (the faces meet at 90 degrees).
  models::TriangleMesh cube;
  for (int axis = 0; axis < 3; ++axis)
    for (const float side : {-1.0f, 1.0f}) {
      const auto base = static_cast<std::uint32_t>(cube.vertices.size());
      Eigen::Vector3f c = Eigen::Vector3f::Zero(), a = Eigen::Vector3f::Zero(),
                      b = Eigen::Vector3f::Zero();
      c[axis] = side;
      a[(axis + 1) % 3] = 1;
      b[(axis + 2) % 3] = side;  // so a x b points along side * axis
      for (const Eigen::Vector3f& q :
           std::vector<Eigen::Vector3f>{c - a - b, c + a - b, c + a + b, c - a + b})
        cube.vertices.push_back(q);
      cube.triangles.push_back({base, base + 1, base + 2});
      cube.triangles.push_back({base, base + 2, base + 3});
    }
  for (const double crease : {0.5, 1.7}) {  // under and over 90 degrees
    const auto normals = models::cornerNormals(cube, crease);
    for (std::size_t t = 0; t < cube.triangles.size(); ++t) {
      const Eigen::Vector3d facet = models::triangleNormal(cube, t);
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d n = normals[3 * t + k].cast<double>();
        if (crease < M_PI / 2) {
          EXPECT_LT((n - facet).norm(), 1e-6);
        } else {  // a crease over 90 degrees smooths the corner: the mean of its three faces
          const Eigen::Vector3d v = cube.vertices[cube.triangles[t][k]].cast<double>();
          EXPECT_LT((n - v.normalized()).norm(), 1e-6);  // angle weights: 90 degrees a face
        }
      }
    }
  }
}

}  // namespace
}  // namespace pipescan::test
