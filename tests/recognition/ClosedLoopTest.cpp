// Tracking (IJCBB, ICNN), Bayesian and semantic estimation and their scoring.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "../TestUtil.hpp"

extern char** environ;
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

recognition::ObservationModel smallModel() {
  // Class 1 is recognised as 1 with 0.6, as 6 with 0.3; class 6 as 6 with 0.5, as 1 with 0.4;
  // the rest spread evenly.
  recognition::ObservationModel m;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m.P[i][j] = i == j ? 0.5 : 0.1;
  m.P[0] = {0.6, 0.025, 0.025, 0.025, 0.025, 0.3};
  m.P[5] = {0.4, 0.025, 0.025, 0.025, 0.025, 0.5};
  return m;
}

TEST(Bayes, PosteriorMatchesTheHandComputedOne) {
  // Algorithm 4 with a uniform prior, observations z = 6 then z = 1:
  // P(X = 1) ~ 0.3 * 0.6 = 0.18, P(X = 6) ~ 0.5 * 0.4 = 0.20, P(X = 2..5) ~ 0.1 * 0.1 = 0.01.
  const auto m = smallModel();
  recognition::ClassPosterior p;
  EXPECT_EQ(p.mostLikely({1, 2, 3, 4, 5, 6}), 0);
  p.update(m.P, 6);
  p.update(m.P, 1);
  const auto P = p.probabilities({1, 2, 3, 4, 5, 6});
  const double sum = 0.18 + 0.20 + 4 * 0.01;
  EXPECT_NEAR(P[0], 0.18 / sum, 1e-12);
  EXPECT_NEAR(P[5], 0.20 / sum, 1e-12);
  EXPECT_NEAR(P[2], 0.01 / sum, 1e-12);
  EXPECT_EQ(p.mostLikely({1, 2, 3, 4, 5, 6}), 6);
  // A third z = 1: 0.108 against 0.08, class 1 now.
  p.update(m.P, 1);
  EXPECT_EQ(p.mostLikely({1, 2, 3, 4, 5, 6}), 1);
  // Two hundred observations do not underflow (logs).
  for (int k = 0; k < 200; ++k) p.update(m.P, 1);
  EXPECT_NEAR(p.probabilities({1, 2, 3, 4, 5, 6})[0], 1.0, 1e-9);
}

TEST(Semantic, ConnectivityRestrictsTheClassesAsTable4Says) {
  using core::Connectivity;
  EXPECT_EQ(recognition::compatibleClasses(Connectivity::kThreePipes), (std::vector<int>{3, 6}));
  EXPECT_EQ(recognition::compatibleClasses(Connectivity::kTwoOrthogonal),
            (std::vector<int>{2, 3, 6}));
  EXPECT_EQ(recognition::compatibleClasses(Connectivity::kTwoCollinear),
            (std::vector<int>{1, 3, 5, 6}));
  EXPECT_EQ(recognition::compatibleClasses(Connectivity::kOneOrNone).size(), 6u);
  recognition::ConnectivityEvidence e;
  e.add(Connectivity::kOneOrNone);
  EXPECT_EQ(e.compatible().size(), 6u);
  e.add(Connectivity::kTwoCollinear);
  EXPECT_EQ(e.compatible(), (std::vector<int>{1, 3, 5, 6}));
  EXPECT_EQ(e.compatible(2).size(), 6u);  // seen once: not yet with two required
  // Seen with two orthogonal pipes too: a tee whose third pipe was out of view before.
  e.add(Connectivity::kTwoOrthogonal);
  EXPECT_EQ(e.compatible(), (std::vector<int>{3, 6}));
  // The Bayesian estimate of the hand-computed case picks 6 among all, and among {2, 3} (no
  // observation favours either) the lower id.
  const auto m = smallModel();
  recognition::ClassPosterior p;
  p.update(m.P, 6);
  p.update(m.P, 1);
  EXPECT_EQ(p.mostLikely({1, 3, 5}), 1);
  EXPECT_EQ(p.mostLikely({2, 3}), 2);
  const auto P = p.probabilities({1, 3, 5});
  EXPECT_NEAR(P[0] + P[2] + P[4], 1.0, 1e-12);
  EXPECT_EQ(P[5], 0.0);
}

TEST(Estimation, EachMethodGivesItsClassPerObservation) {
  // One object (a Ball-Valve, connected to 2 collinear pipes) seen three times: recognised as
  // 6, 6, 1. The descriptor says 6, 6, 1; Bayes 6, 6, 6 (below); semantic the same, 1 and 6
  // both being compatible with 2 collinear pipes.
  std::vector<std::vector<recognition::Observation>> scans(3);
  const int z[] = {6, 6, 1};
  recognition::ScanObjects s;
  std::vector<recognition::ScanObjects> objects;
  for (int k = 0; k < 3; ++k) {
    recognition::Observation o;
    o.group = core::Connectivity::kTwoCollinear;
    o.described = {z[k]};
    o.margin = {1.5};
    o.prepared_points = 500;
    o.instance = 7;
    o.class_id = 1;
    scans[k].push_back(o);
    s.positions = {Vector3d(0, 0, 2)};
    s.instances = {7};
    objects.push_back(s);
  }
  const auto tracking = recognition::trackObjects(objects, recognition::Association::kTruth);
  ASSERT_EQ(tracking.tracks.size(), 1u);
  const auto e = recognition::estimateClasses(scans, tracking, 0, smallModel());
  EXPECT_EQ(e.descriptor, (std::vector<std::vector<int>>{{6}, {6}, {1}}));
  // z = 6, 6: P(1) ~ 0.09, P(6) ~ 0.25; then z = 1: 0.054 against 0.1.
  EXPECT_EQ(e.bayesian, (std::vector<std::vector<int>>{{6}, {6}, {6}}));
  EXPECT_EQ(e.semantic, e.bayesian);
  // Rejection leaves out views with a margin under its threshold.
  scans[0][0].margin = {1.01};
  scans[1][0].margin = {1.01};
  recognition::EstimationConfig reject;
  reject.reject = true;
  const auto r = recognition::estimateClasses(scans, tracking, 0, smallModel(), reject);
  EXPECT_EQ(r.used, (std::vector<std::vector<char>>{{0}, {0}, {1}}));
  // Until a view is kept the track gives the descriptor's class; then the posterior's.
  EXPECT_EQ(r.bayesian, (std::vector<std::vector<int>>{{6}, {6}, {1}}));
  recognition::EstimationConfig nothing_before = reject;
  nothing_before.descriptor_until_kept = false;
  const auto n = recognition::estimateClasses(scans, tracking, 0, smallModel(), nothing_before);
  EXPECT_EQ(n.bayesian, (std::vector<std::vector<int>>{{0}, {0}, {1}}));
  EXPECT_EQ(n.semantic, n.bayesian);
  // The semantic estimate: a 3-pipe object cannot be a Ball-Valve.
  for (auto& scan : scans) scan[0].group = core::Connectivity::kThreePipes;
  // Bayes alone, from z = 1: class 1 (0.6); among {3, 6} z = 1 says 6 (0.4 against 0.1).
  const auto sem = recognition::estimateClasses(scans, tracking, 0, smallModel(), reject);
  EXPECT_EQ(sem.bayesian[2][0], 1);
  EXPECT_EQ(sem.semantic[2][0], 6);
  // Before a view is kept, a descriptor class the groups rule out is no estimate.
  scans[0][0].described = {1};
  const auto ruled_out = recognition::estimateClasses(scans, tracking, 0, smallModel(), reject);
  EXPECT_EQ(ruled_out.bayesian[0][0], 1);
  EXPECT_EQ(ruled_out.semantic[0][0], 0);
  EXPECT_EQ(ruled_out.semantic[1][0], 6);
}

// A model whose two margin bands disagree: a sure view (margin 1.2 or more) of class 1 is
// class 1 with 0.9; an unsure one is 1 or 6 alike (0.45 each) whatever the class is.
recognition::ObservationModel bandedModel() {
  recognition::ObservationModel m = smallModel();
  recognition::ObservationModel::Band unsure{1.05, 10, {}}, sure{1.2, 10, {}};
  for (int i = 0; i < 6; ++i) {
    unsure.P[i] = {0.45, 0.025, 0.025, 0.025, 0.025, 0.45};
    for (int j = 0; j < 6; ++j) sure.P[i][j] = i == j ? 0.9 : 0.02;
  }
  m.bands = {unsure, sure};
  return m;
}

TEST(Estimation, EachViewIsReadThroughItsMarginsBand) {
  const auto m = bandedModel();
  EXPECT_EQ(&m.forMargin(1.0), &m.bands[0].P);  // below every band: the first
  EXPECT_EQ(&m.forMargin(1.1), &m.bands[0].P);
  EXPECT_EQ(&m.forMargin(1.2), &m.bands[1].P);
  EXPECT_EQ(&m.forMargin(9.0), &m.bands[1].P);
  recognition::ObservationModel plain = m;
  plain.bands.clear();
  EXPECT_EQ(&plain.forMargin(9.0), &plain.P);
  // One object seen as 6 twice without margin (1.1), then as 1 with a clear one (1.6).
  std::vector<std::vector<recognition::Observation>> scans(3);
  std::vector<recognition::ScanObjects> objects;
  const int z[] = {6, 6, 1};
  const double margin[] = {1.1, 1.1, 1.6};
  for (int k = 0; k < 3; ++k) {
    recognition::Observation o;
    o.described = {z[k]};
    o.margin = {margin[k]};
    o.prepared_points = 500;
    o.instance = 3;
    o.class_id = 1;
    scans[k].push_back(o);
    recognition::ScanObjects s;
    s.positions = {Vector3d(0, 0, 2)};
    s.instances = {3};
    objects.push_back(s);
  }
  const auto tracking = recognition::trackObjects(objects, recognition::Association::kTruth);
  recognition::EstimationConfig reject;
  reject.reject = true;
  // Through the bands the unsure views favour nothing and the sure one decides: class 1.
  const auto banded = recognition::estimateClasses(scans, tracking, 0, m, reject);
  EXPECT_EQ(banded.bayesian[2][0], 1);
  // One matrix for all (smallModel): 0.3 * 0.3 * 0.6 = 0.054 for 1 against 0.1 for 6.
  const auto one = recognition::estimateClasses(scans, tracking, 0, plain, reject);
  EXPECT_EQ(one.bayesian[2][0], 6);
}

TEST(ObservationModel, IsCountedOnTheViewsThatCountPerMarginBand) {
  // Scan 0: an Elbow taken for a 3-Way without margin, an Elbow right with a clear one, a
  // crop not described, a false detection. Scan 1: an Elbow right, too small to count.
  auto view = [](int class_id, int described, double margin, std::size_t points) {
    recognition::Observation o;
    o.class_id = class_id;
    o.described = {described};
    o.margin = {margin};
    o.prepared_points = points;
    return o;
  };
  const std::vector<std::vector<recognition::Observation>> scans = {
      {view(2, 6, 1.1, 400), view(2, 2, 1.5, 400), view(3, 0, 1.0, 400), view(0, 1, 2.0, 400)},
      {view(2, 2, 2.0, 100)}};
  // Every described view of known class, one matrix: Elbow rows 1 x 6 and 2 x 2.
  const auto every = recognition::measureObservationModel(scans, 0, {}, {}, "test");
  EXPECT_TRUE(every.bands.empty());
  EXPECT_DOUBLE_EQ(every.P[1][1], 3.0 / 9);
  EXPECT_DOUBLE_EQ(every.P[1][5], 2.0 / 9);
  EXPECT_DOUBLE_EQ(every.P[2][2], 1.0 / 6);  // the R-Tee crop was not described
  EXPECT_EQ(every.source, "test");
  // The views rejection keeps (150 points, margin 1.05), in bands from 1.05 and from 1.2.
  recognition::EstimationConfig reject;
  reject.reject = true;
  const auto banded = recognition::measureObservationModel(scans, 0, reject, {1.2}, "test");
  ASSERT_EQ(banded.bands.size(), 2u);
  EXPECT_DOUBLE_EQ(banded.bands[0].min_margin, 1.05);
  EXPECT_DOUBLE_EQ(banded.bands[1].min_margin, 1.2);
  EXPECT_EQ(banded.bands[0].views, 1u);
  EXPECT_EQ(banded.bands[1].views, 1u);
  EXPECT_DOUBLE_EQ(banded.bands[0].P[1][5], 2.0 / 7);
  EXPECT_DOUBLE_EQ(banded.bands[1].P[1][1], 2.0 / 7);
  EXPECT_DOUBLE_EQ(banded.P[1][1], 2.0 / 8);  // both kept views, one matrix
}

TEST(Scoring, AccuracyRecallAndPrecisionByHand) {
  // Class 1: 3 observations given 1, 1, 6; class 6: 1 observation given 6; one false detection
  // given 6. Class 1: recall 2/3, precision 2/2; class 6: recall 1/1, precision 1/3.
  std::vector<std::vector<recognition::Observation>> scans(1);
  std::vector<std::vector<int>> given(1);
  auto add = [&](int truth, int g) {
    recognition::Observation o;
    o.class_id = truth;
    o.instance = truth > 0 ? truth : -1;
    scans[0].push_back(o);
    given[0].push_back(g);
  };
  add(1, 1), add(1, 1), add(1, 6), add(6, 6), add(0, 6);
  const auto s = recognition::scoreClasses(scans, given);
  EXPECT_EQ(s.observations, 4);
  EXPECT_EQ(s.false_detections, 1);
  EXPECT_DOUBLE_EQ(s.recall[0], 2.0 / 3);
  EXPECT_DOUBLE_EQ(s.precision[0], 1.0);
  EXPECT_DOUBLE_EQ(s.recall[5], 1.0);
  EXPECT_DOUBLE_EQ(s.precision[5], 1.0 / 3);
  // Accuracy over all 5: class 1 wrong once (FN), class 6 wrong twice (FP).
  EXPECT_DOUBLE_EQ(s.accuracy[0], 4.0 / 5);
  EXPECT_DOUBLE_EQ(s.accuracy[5], 3.0 / 5);
  EXPECT_FALSE(s.present[1]);
  EXPECT_DOUBLE_EQ(s.mean_recall_percent, (200.0 / 3 + 100.0) / 2);
}

TEST(Scoring, TrackingCountsPairingsPurityAndFragmentation) {
  // Two scans of objects 1 and 2; the tracker swapped them in the second scan.
  std::vector<std::vector<recognition::Observation>> scans(
      2, std::vector<recognition::Observation>(2));
  scans[0][0].instance = scans[1][0].instance = 1;
  scans[0][1].instance = scans[1][1].instance = 2;
  recognition::TrackingResult t;
  t.tracks.resize(2);
  t.tracks[0].observations = {{0, 0}, {1, 1}};
  t.tracks[1].observations = {{0, 1}, {1, 0}};
  t.track_of = {{0, 1}, {1, 0}};
  const auto s = recognition::scoreTracking(scans, t, {});
  EXPECT_EQ(s.pairings, 2);
  EXPECT_EQ(s.pairings_correct, 0);
  EXPECT_EQ(s.pairings_possible, 2);
  EXPECT_DOUBLE_EQ(s.purity, 0.5);
  EXPECT_DOUBLE_EQ(s.fragmentation, 2.0);
}

TEST(ObservationModel, LoadsWhatItWritesAndNamesABadFile) {
  test::TempDir dir;
  auto m = smallModel();
  m.source = "test";
  recognition::writeObservationModel(m, "cvfh", dir.path() / "model.json");
  const auto back = recognition::loadObservationModel(dir.path() / "model.json");
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(back.P[i][j], m.P[i][j], 1e-15);
  EXPECT_TRUE(back.bands.empty());
  // With margin bands: each band's start, views and matrix come back.
  const auto banded = bandedModel();
  recognition::writeObservationModel(banded, "cvfh", dir.path() / "banded.json");
  const auto bands = recognition::loadObservationModel(dir.path() / "banded.json");
  ASSERT_EQ(bands.bands.size(), 2u);
  for (std::size_t b = 0; b < 2; ++b) {
    EXPECT_EQ(bands.bands[b].min_margin, banded.bands[b].min_margin);
    EXPECT_EQ(bands.bands[b].views, banded.bands[b].views);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        EXPECT_NEAR(bands.bands[b].P[i][j], banded.bands[b].P[i][j], 1e-15);
  }
  // Bands out of order are refused, naming the key.
  std::string text = core::readFile(dir.path() / "banded.json");
  const auto at = text.find("\"min_margin\": 1.2");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, std::string("\"min_margin\": 1.2").size(), "\"min_margin\": 1.0");
  core::writeFileAtomic(dir.path() / "unordered.json", text);
  try {
    recognition::loadObservationModel(dir.path() / "unordered.json");
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bands[1].min_margin"), std::string::npos) << e.what();
  }
  // A negative count of views is refused too (it would read as a huge one).
  text = core::readFile(dir.path() / "banded.json");
  const auto views = text.find("\"views\": 10");
  ASSERT_NE(views, std::string::npos) << text;
  text.replace(views, std::string("\"views\": 10").size(), "\"views\": -3");
  core::writeFileAtomic(dir.path() / "negative.json", text);
  EXPECT_THROW(recognition::loadObservationModel(dir.path() / "negative.json"), core::InputError);
  core::writeFileAtomic(dir.path() / "bad.json", R"({"class_ids": [1,2,3,4,5,6], "P": [[1]]})");
  try {
    recognition::loadObservationModel(dir.path() / "bad.json");
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
  }
  // A class listed twice would leave another class's row empty (log 0 in the filter).
  core::writeFileAtomic(dir.path() / "twice.json",
                        R"({"class_ids": [1,1,3,4,5,6], "P": [[0.5,0.1,0.1,0.1,0.1,0.1],
                        [0.5,0.1,0.1,0.1,0.1,0.1],[0.5,0.1,0.1,0.1,0.1,0.1],
                        [0.5,0.1,0.1,0.1,0.1,0.1],[0.5,0.1,0.1,0.1,0.1,0.1],
                        [0.5,0.1,0.1,0.1,0.1,0.1]]})");
  EXPECT_THROW(recognition::loadObservationModel(dir.path() / "twice.json"), core::InputError);
  // Counts to probabilities: Laplace's rule.
  std::array<std::array<int, 6>, 6> counts{};
  counts[0][0] = 4;
  const auto c = recognition::observationModelFromCounts(counts, "counts");
  EXPECT_DOUBLE_EQ(c.P[0][0], 5.0 / 10);
  EXPECT_DOUBLE_EQ(c.P[0][1], 1.0 / 10);
  EXPECT_DOUBLE_EQ(c.P[1][1], 1.0 / 6);
}

}  // namespace
}  // namespace pipescan

namespace pipescan {
namespace {

namespace fs = std::filesystem;
using test::readText;
using test::runPipescan;
using test::TempDir;

// `pipescan closed-loop` end to end on the default mission's first 10 scans, against a
// level-0 database, P(Z|X) measured on 3 scans of one random structure.
class ClosedLoopCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    ASSERT_EQ(
        runPipescan("views --level 0 --quiet --out " + (dir_->path() / "db").string()).exit_code,
        0);
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string args(const fs::path& out) {
    return "closed-loop --scans 10 --calibration-structures 1 --calibration-scans 3 --db " +
           (dir_->path() / "db").string() + " --out " + out.string();
  }
  static TempDir* dir_;
};
TempDir* ClosedLoopCommand::dir_ = nullptr;

TEST_F(ClosedLoopCommand, TenScansAreTrackedEstimatedAndScoredTheSameWithAnyThreadCount) {
  const fs::path out = dir_->path() / "out";
  const auto r = runPipescan(args(out) + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = nlohmann::json::parse(readText(out / "metrics.json"));
  EXPECT_EQ(m.at("scans").get<int>(), 10);
  // Ten scans of the 13-object test structure from 3 to 4 m: about 11 true objects found in
  // each (the whole mission: 11.6), under 20 % false detections (the mission: 11.6 %).
  EXPECT_GE(m.at("observations").get<int>(), 80);
  EXPECT_LT(m.at("false_detections").get<double>(), 0.2 * m.at("observations").get<double>());
  // IJCBB pairs the consecutive scans' objects (the mission: 99.8 % right, 97 % of those to
  // make made); the oracle is right by construction.
  const auto& ij = m.at("tracking").at("ijcbb");
  EXPECT_GE(ij.at("pairing_precision").get<double>(), 0.98);
  EXPECT_GE(ij.at("pairing_recall").get<double>(), 0.85);
  EXPECT_DOUBLE_EQ(m.at("tracking").at("truth").at("pairing_precision").get<double>(), 1.0);
  // Every set-up and method scores every observation once: each row of counts plus the views
  // given no class is that class's observations; the classes of false detections add up to
  // at most their number. (Whether fusion helps is measured on whole missions, in the report:
  // ten scans and a 3-scan P(Z|X) are too few to say.)
  const auto& setups = m.at("setups");
  ASSERT_EQ(setups.size(), 4u);
  EXPECT_EQ(m.at("headline_setup").get<std::string>(), setups.back().at("name").get<std::string>());
  // The headline reads each kept view's P(Z|X) from its margin band: 1.05 to 1.2, 1.2 on.
  const auto& bands =
      setups.back().at("descriptors").at("cvfh").at("observation_model").at("bands");
  ASSERT_EQ(bands.size(), 2u);
  EXPECT_DOUBLE_EQ(bands[0].at("min_margin").get<double>(), 1.05);
  EXPECT_DOUBLE_EQ(bands[1].at("min_margin").get<double>(), 1.2);
  EXPECT_FALSE(
      setups.front().at("descriptors").at("cvfh").at("observation_model").contains("bands"));
  for (const auto& setup : setups)
    for (const char* d : {"cvfh", "ourcvfh"})
      for (const char* method : {"descriptor", "bayesian", "semantic"}) {
        const auto& c = setup.at("descriptors").at(d).at(method);
        int total = 0, false_given = 0;
        for (int i = 0; i < 6; ++i) {
          total += c.at("unrecognised")[i].get<int>();
          false_given += c.at("false_detections_given")[i].get<int>();
          for (int j = 0; j < 6; ++j) total += c.at("counts")[i][j].get<int>();
        }
        EXPECT_EQ(total, m.at("observations").get<int>()) << d << " " << method;
        EXPECT_LE(false_given, m.at("false_detections").get<int>());
        const double rate = c.at("average_recognition_percent").get<double>();
        EXPECT_TRUE(rate >= 0 && rate <= 100) << rate;
      }
  for (const char* f : {"report.md", "map.png", "bars-cvfh.png", "heatmap-cvfh-semantic.png",
                        "heatmap-ourcvfh-model.png", "calibration/observation-crops-cvfh.json",
                        "calibration/observation-crops-bands-ourcvfh.json"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  // observations.csv: a row per observation and false detection, and its headline semantic
  // column gives the headline set-up's CVFH counts.
  std::istringstream csv(readText(out / "observations.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(line.rfind("scan,candidate,track,instance,class_id,group,range_m,prepared_points,"
                       "cvfh_descriptor,cvfh_margin,cvfh_used,cvfh_bayesian,cvfh_semantic,",
                       0),
            0u)
      << line;
  int rows = 0, false_rows = 0;
  std::array<std::array<int, 6>, 6> semantic{};
  while (std::getline(csv, line)) {
    ++rows;
    // The group is quoted and holds commas: split the fields before and after it.
    const std::size_t q0 = line.find('"'), q1 = line.find('"', q0 + 1);
    ASSERT_NE(q1, std::string::npos) << line;
    std::vector<std::string> head, tail;
    std::string field;
    for (std::istringstream in(line.substr(0, q0)); std::getline(in, field, ',');)
      head.push_back(field);
    for (std::istringstream in(line.substr(q1 + 2)); std::getline(in, field, ',');)
      tail.push_back(field);
    ASSERT_EQ(head.size(), 5u) << line;
    ASSERT_EQ(tail.size(), 12u) << line;
    const int truth = std::stoi(head[4]), given = std::stoi(tail[6]);
    if (truth == 0) ++false_rows;
    if (truth > 0 && given > 0) ++semantic[truth - 1][given - 1];
  }
  EXPECT_EQ(rows, m.at("observations").get<int>() + m.at("false_detections").get<int>());
  EXPECT_EQ(false_rows, m.at("false_detections").get<int>());
  const auto& counts = setups.back().at("descriptors").at("cvfh").at("semantic").at("counts");
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) EXPECT_EQ(semantic[i][j], counts[i][j].get<int>()) << i << j;
  // One thread: the same bytes.
  const fs::path one = dir_->path() / "out-1";
  ASSERT_EQ(runPipescan(args(one) + " --threads 1 --quiet").exit_code, 0);
  for (const char* f :
       {"metrics.json", "observations.csv", "report.md", "map.png", "bars-ourcvfh.png"})
    EXPECT_EQ(readText(one / f), readText(out / f)) << f;
}

TEST_F(ClosedLoopCommand, KilledRunResumesToTheSameBytes) {
  // SIGKILL once the scan pipeline has finished a few scans, rerun, compare with a whole run.
  const fs::path out = dir_->path() / "killed";
  const std::string exec_cmd = "exec " + std::string(PIPESCAN_EXE) + " " + args(out) + " --quiet";
  const char* argv[] = {"/bin/sh", "-c", exec_cmd.c_str(), nullptr};
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(out / "recognize" / "scan-0003.json") &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it was killed";
  ASSERT_FALSE(fs::exists(out / "metrics.json"));
  const auto r = runPipescan(args(out) + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path whole = dir_->path() / "whole";
  ASSERT_EQ(runPipescan(args(whole) + " --quiet").exit_code, 0);
  for (const char* f : {"metrics.json", "observations.csv", "report.md", "map.png",
                        "calibration/observation-crops-cvfh.json"})
    EXPECT_EQ(readText(out / f), readText(whole / f)) << f;
}

TEST_F(ClosedLoopCommand, BadInputsExitTwoNamingTheFileAndWriteNothing) {
  const fs::path out = dir_->path() / "bad";
  auto r = runPipescan("closed-loop /no/such/scene.yaml --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/no/such/scene.yaml"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  const fs::path confusion = dir_->path() / "bad-confusion";
  fs::create_directories(confusion);
  core::writeFileAtomic(confusion / "observation-cvfh.json", "{\"P\": 3}");
  r = runPipescan("closed-loop --descriptor cvfh --confusion " + confusion.string() + " --out " +
                  out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("observation-cvfh.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// A noiseless mission with the scans assembled on the true motion, around a small
// structure (a tee with a valve, an elbow and a socket on its three ports): the rebuilt scene
// validates and matches the true one object for object, pipe for pipe.
TEST(ClosedLoopTwin, NoiselessMissionOfASmallStructureIsRebuiltObjectForObject) {
  TempDir dir;
  const fs::path scene = dir.path() / "small.yaml", orbit = dir.path() / "orbit.yaml";
  core::writeFileAtomic(
      scene,
      "name: small\ntank: {size: [16, 8, 5]}\nobjects:\n"
      "  - {id: tee, model: r-tee, position: [0, 0, 0.6], rotation_deg: [90, 0, 0]}\n"
      "  - {id: valve, model: ball-valve, attach: {port: a, to: tee.b, pipe_length: 0.3}}\n"
      "  - {id: elbow, model: elbow, attach: {port: a, to: tee.a, pipe_length: 0.25}}\n"
      "  - {id: socket, model: r-socket, attach: {port: a, to: tee.c, pipe_length: 0.2}}\n");
  core::writeFileAtomic(
      orbit,
      "name: small-orbit\nmount: {position: [0.6, 0.0, -0.3], tilt_down_deg: 25}\n"
      "trajectory:\n  orbit: {center: [0, 0], radius: 2.6, height: 1.9, stations: 16, "
      "laps: 1, start_angle_deg: -90, hold_s: 2.5, transit_s: 2.0}\n");
  const fs::path db = dir.path() / "db", out = dir.path() / "out";
  ASSERT_EQ(runPipescan("views --mode scanner --crops --quiet --out " + db.string()).exit_code, 0);
  const auto r = runPipescan("closed-loop " + scene.string() + " --trajectory " + orbit.string() +
                             " --noise-scale 0 --deskew truth --db " + db.string() +
                             " --calibration-structures 1 --calibration-scans 3"
                             " --quiet --twin " +
                             (dir.path() / "twin.yaml").string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(readText(dir.path() / "twin.yaml"), readText(out / "twin-cvfh.yaml"));
  const auto check = runPipescan("scene check " + (out / "twin-cvfh.yaml").string());
  EXPECT_EQ(check.exit_code, 0) << check.err;
  const auto m = nlohmann::json::parse(readText(out / "metrics.json"));
  const auto& s = m.at("structure").at("cvfh");
  EXPECT_EQ(s.at("check"), "valid");
  const auto& score = s.at("score");
  EXPECT_EQ(score.at("found"), 4);
  EXPECT_EQ(s.at("objects"), 4);
  EXPECT_EQ(score.at("connections_right"), 3);
  EXPECT_EQ(score.at("twin_connections"), 3);
  // Each object within 2 cm and 3 degrees (a quarter of the smallest object; measured: 3.0 to
  // 8.5 mm and 0.1 degrees once squared, the Elbow's 6 poses of its class the least sure).
  for (const auto& o : score.at("objects")) {
    EXPECT_LT(o.at("position_error_m").get<double>(), 0.02) << o.dump();
    EXPECT_LT(o.at("angle_error_deg").get<double>(), 3.0) << o.dump();
  }
}

}  // namespace
}  // namespace pipescan
