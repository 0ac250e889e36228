#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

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

}  // namespace
}  // namespace pipescan::test
