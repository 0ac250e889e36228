// IJCBB (§3.1, Eq. 2) and ICNN on object sets with a known motion, extra, missing and
// repeated objects, navigation jumps and dropouts.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../TestUtil.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/experiment/ClosedLoop.hpp"
#include "pipescan/recognition/estimation/ClassEstimation.hpp"
#include "pipescan/recognition/estimation/ObjectEstimation.hpp"
#include "pipescan/recognition/scoring/ClosedLoopScore.hpp"
#include "pipescan/recognition/tracking/Ijcbb.hpp"
#include "pipescan/recognition/tracking/ObjectTracking.hpp"

namespace pipescan {
namespace {

namespace fs = std::filesystem;
using Eigen::Isometry3d;
using Eigen::Vector3d;
using recognition::ijcbb;

Isometry3d motion(double yaw_rad, const Vector3d& t) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = t;
  return T;
}

// Object locations as a scan sees them: `world` through T_world_scanner, with a seeded error
// of `noise_m` per axis (the segmentation's localisation error is about 2 cm).
std::vector<Vector3d> seen(const std::vector<Vector3d>& world, const Isometry3d& T_world_scanner,
                           double noise_m, std::uint64_t seed) {
  core::Rng rng(seed);
  std::vector<Vector3d> out;
  for (const auto& p : world)
    out.push_back(T_world_scanner.inverse() * p +
                  noise_m * Vector3d(rng.normal(), rng.normal(), rng.normal()));
  return out;
}

TEST(Ijcbb, KnownMotionWithExtraAndMissingObjectsGivesTheTruePairsAndTransform) {
  // Eight objects of a structure (irregular, as Table 4's mix makes them); scan F sees seven of
  // them, scan E five of those plus two false detections, 0.4 m and 12 deg apart.
  const std::vector<Vector3d> world = {{0, 0, 0.3},      {0.6, 0.1, 0.3},  {0.9, 0.8, 0.5},
                                       {0.2, 1.1, 0.3},  {-0.5, 0.7, 0.9}, {-0.4, -0.6, 0.3},
                                       {1.3, -0.3, 0.7}, {0.5, 0.5, 1.1}};
  const Isometry3d T_world_F = motion(0.3, {-2.5, 0.4, 2.0});
  const Isometry3d T_world_E = motion(0.3 + 0.21, {-2.2, 0.1, 2.05});
  const std::vector<Vector3d> F = seen({world.begin(), world.begin() + 7}, T_world_F, 0.01, 1);
  std::vector<Vector3d> E =
      seen({world[6], world[2], world[7], world[0], world[4]}, T_world_E, 0.01, 2);
  E.push_back(T_world_E.inverse() * Vector3d(2.0, 2.0, 0.4));   // a false detection
  E.push_back(T_world_E.inverse() * Vector3d(-1.0, 1.5, 0.4));  // another
  // Navigation believes the vehicle did not move.
  const auto r = ijcbb(E, F, T_world_F.inverse() * T_world_F);
  const std::vector<int> expected = {6, 2, -1, 0, 4, -1, -1};  // world[7] is not in F
  EXPECT_EQ(r.pairing, expected);
  EXPECT_EQ(r.pairs, 4);
  ASSERT_TRUE(r.rotation_solved);
  const Isometry3d T_F_E = T_world_F.inverse() * T_world_E;
  // Four pairs with 1 cm errors per axis over about a metre fix the rotation to about
  // 0.012 rad (sigma * sqrt(3) / (spread * sqrt(4))): 0.04 is over 3 sigma. At the objects the
  // transform errs by about the noise (1.7 cm in 3D; 4 cm bounds it); at the sensor, 3 m
  // away, by the rotation's lever arm.
  EXPECT_LT(
      Eigen::AngleAxisd(T_F_E.linear().transpose() * r.T_features_measurements.linear()).angle(),
      0.04);
  for (int i : {0, 1, 3, 4})
    EXPECT_LT((T_F_E * E[i] - r.T_features_measurements * E[i]).norm(), 0.04) << i;
  EXPECT_LT((T_F_E.translation() - r.T_features_measurements.translation()).norm(), 0.15);
}

TEST(Ijcbb, ThreeEquidistantObjectsAreResolvedByTheSmallestRotation) {
  // Figure 8: three objects at the corners of an equilateral triangle; every cyclic
  // permutation keeps the three distances. The robot turned by 5 deg and moved 0.2 m.
  std::vector<Vector3d> world;
  for (int k = 0; k < 3; ++k)
    world.push_back({std::cos(2 * M_PI * k / 3), std::sin(2 * M_PI * k / 3), 0.5});
  const Isometry3d T_world_F = Isometry3d::Identity();
  const Isometry3d T_world_E = motion(0.087, {0.2, 0.0, 0.0});
  const auto F = seen(world, T_world_F, 0.0, 1);
  for (int shift = 0; shift < 3; ++shift) {
    // The measurements listed in another order: the answer must not depend on it.
    std::vector<Vector3d> w = {world[shift], world[(shift + 1) % 3], world[(shift + 2) % 3]};
    const auto E = seen(w, T_world_E, 0.0, 2);
    const auto r = ijcbb(E, F, Isometry3d::Identity());
    const std::vector<int> expected = {shift, (shift + 1) % 3, (shift + 2) % 3};
    EXPECT_EQ(r.pairing, expected) << "shift " << shift;
    EXPECT_NEAR(r.rotation_rad, 0.087, 1e-6);
  }
  // With the heading predicted 10 deg off the wrong solutions turn by 110 and 130 deg from the
  // prediction, the right one by 15: still the right one.
  const auto E = seen(world, T_world_E, 0.0, 2);
  const auto r = ijcbb(E, F, motion(-0.087, {0, 0, 0}));
  EXPECT_EQ(r.pairing, (std::vector<int>{0, 1, 2}));
}

TEST(Ijcbb, RepetitiveStructureTakesTheSmallMotion) {
  // A 3 x 3 lattice at 0.5 m: a scan of six of its nodes matches the map shifted by a node
  // too; only the small motion is right.
  std::vector<Vector3d> world;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) world.push_back({0.5 * i, 0.5 * j, 0.4});
  const Isometry3d T_world_E = motion(0.02, {0.1, -0.05, 0});
  const std::vector<Vector3d> part = {world[0], world[1], world[3], world[4], world[6], world[7]};
  const auto E = seen(part, T_world_E, 0.005, 3);
  const auto r = ijcbb(E, world, Isometry3d::Identity());
  EXPECT_EQ(r.pairing, (std::vector<int>{0, 1, 3, 4, 6, 7}));
  EXPECT_LT(r.translation_m, 0.2);
}

TEST(Ijcbb, TwoObjectsOneAboveTheOtherAreNotPairedCrosswise) {
  // An elbow with a socket 24 cm above it (random structure 22): paired crosswise, every
  // inter-object distance to the others (all about level) changes by under 10 cm, so Eq. 2
  // holds for both hypotheses, and a slight tilt of the roto-translation fits the swap about
  // as well. Where the prediction's tilt is off by about that much (the map's means drift
  // too), a motion-only tie-break takes the swap; there it swapped them in alternate scans.
  // The right pairs fit their own roto-translation better (joint distance) and must win.
  // The others are 0.9 m or more away (nearer, the swap breaks Eq. 2).
  const std::vector<Vector3d> world = {{-0.8, -0.8, 0.35}, {0.8, -0.8, 0.35}, {0.8, 0.8, 0.35},
                                       {-0.8, 0.8, 0.35},  {0.0, -0.9, 0.40}, {0.9, 0.0, 0.35},
                                       {0.1, 0.0, 0.53},   {0.1, 0.0, 0.77}};
  const Isometry3d T_world_E = motion(0.03, {0.05, -0.04, 0.0});
  recognition::IjcbbConfig motion_only;
  motion_only.residual_tie = std::numeric_limits<double>::infinity();
  int swapped_by_motion_only = 0;
  for (int k = 0; k <= 40; ++k) {
    const auto E = seen(world, T_world_E, 0.01, 10 + static_cast<std::uint64_t>(k));
    // The prediction's tilt off by -0.2 to 0.2 rad about either horizontal axis.
    Isometry3d predicted = motion(0.03, {0.05, -0.04, 0.0});
    const double tilt = 0.01 * (k - 20);
    predicted.linear() =
        predicted.linear() *
        Eigen::AngleAxisd(tilt, k % 2 ? Vector3d::UnitX() : Vector3d::UnitY()).toRotationMatrix();
    const auto r = ijcbb(E, world, predicted);
    EXPECT_EQ(r.pairing, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7})) << "tilt " << tilt;
    const auto old = ijcbb(E, world, predicted, motion_only);
    swapped_by_motion_only += old.pairing[6] == 7 && old.pairing[7] == 6;
  }
  // The case is a real one: the motion-only rule swaps in 17 of these 41.
  EXPECT_GT(swapped_by_motion_only, 0);
}

TEST(Ijcbb, OneMetreJumpDefeatsIcnnButNotIjcbb) {
  // Two scans of five objects from nearly the same place; between them the navigation jumps
  // 1 m sideways (DVL multipath), so dead reckoning places the second scan's objects 1 m off.
  const std::vector<Vector3d> world = {
      {0, 0, 0.3}, {0.6, 0.1, 0.3}, {0.9, 0.8, 0.5}, {0.2, 1.1, 0.3}, {-0.5, 0.7, 0.9}};
  const Isometry3d T0 = motion(0.0, {-3, 0, 2}), T1 = motion(0.05, {-2.95, 0.1, 2});
  recognition::ScanObjects s0, s1;
  s0.T_world_scanner_nav = T0;
  s0.positions = seen(world, T0, 0.01, 4);
  s1.T_world_scanner_nav = motion(0.05, {-2.95, 1.1, 2});  // the jump
  s1.positions = seen({world[4], world[3], world[2], world[1], world[0]}, T1, 0.01, 5);
  s0.instances = {0, 1, 2, 3, 4};
  s1.instances = {4, 3, 2, 1, 0};
  const auto icnn = recognition::trackObjects({s0, s1}, recognition::Association::kIcnn);
  const auto ij = recognition::trackObjects({s0, s1}, recognition::Association::kIjcbb);
  // ICNN's 25 cm gate finds nothing 1 m away: five new tracks (or, nearer objects, wrong ones).
  int icnn_right = 0, ijcbb_right = 0;
  for (int i = 0; i < 5; ++i) {
    icnn_right += icnn.track_of[1][i] == icnn.track_of[0][s1.instances[i]];
    ijcbb_right += ij.track_of[1][i] == ij.track_of[0][s1.instances[i]];
  }
  EXPECT_LE(icnn_right, 1);
  EXPECT_EQ(ijcbb_right, 5);
  EXPECT_EQ(ij.tracks.size(), 5u);
  // And IJCBB puts the second scan's objects where they truly are (1 cm noise: within 3 cm),
  // the 1 m jump undone (at the sensor, 3 m from the objects, the rotation's error adds some).
  for (int i = 0; i < 5; ++i)
    EXPECT_LT((ij.T_map_scanner[1] * s1.positions[i] - T1 * s1.positions[i]).norm(), 0.03);
  EXPECT_LT((ij.T_map_scanner[1].translation() - T1.translation()).norm(), 0.15);
}

TEST(Ijcbb, ADropoutBeyondTheGateIsFoundByWideningIt) {
  // A DVL dropout while the vehicle transits: the prediction puts the scan 2.5 m off, beyond
  // the 1.5 m gate, so no true pair is a candidate. Doubled once (3 m), the gate lets all
  // seven through and the search finds them; without widening it pairs fewer.
  const std::vector<Vector3d> world = {{0, 0, 0.3},     {0.6, 0.1, 0.3},  {0.9, 0.8, 0.5},
                                       {0.2, 1.1, 0.3}, {-0.5, 0.7, 0.9}, {-0.4, -0.6, 0.3},
                                       {1.3, -0.3, 0.7}};
  const Isometry3d T_world_E = motion(0.02, {-2.8, 0.2, 2.0});
  const auto E = seen(world, T_world_E, 0.01, 6);
  const Isometry3d predicted = motion(0.02, {-2.8, 2.7, 2.0});  // 2.5 m off
  const auto r = ijcbb(E, world, predicted);
  EXPECT_EQ(r.pairing, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_LT((r.T_features_measurements.translation() - T_world_E.translation()).norm(), 0.05);
  recognition::IjcbbConfig fixed;
  fixed.gate_widenings = 0;
  EXPECT_LT(ijcbb(E, world, predicted, fixed).pairs, 7);
}

TEST(Ijcbb, SearchBudgetEndsWithTheBestSoFar) {
  // Twenty objects on a line at 0.1 m: many hypotheses agree; a tiny budget must still
  // return a valid (jointly compatible) pairing and say it ran out.
  std::vector<Vector3d> line;
  for (int k = 0; k < 20; ++k) line.push_back({0.1 * k, 0, 0});
  recognition::IjcbbConfig config;
  config.max_nodes = 500;
  const auto r = ijcbb(line, line, Isometry3d::Identity(), config);
  EXPECT_TRUE(r.budget_exhausted);
  EXPECT_EQ(r.pairing.size(), 20u);
  for (std::size_t i = 0; i < 20; ++i)
    for (std::size_t k = 0; k < i; ++k) {
      if (r.pairing[i] < 0 || r.pairing[k] < 0) continue;
      EXPECT_LT(
          std::abs((line[i] - line[k]).norm() - (line[r.pairing[i]] - line[r.pairing[k]]).norm()),
          config.distance_tolerance_m);
    }
}

}  // namespace
}  // namespace pipescan
