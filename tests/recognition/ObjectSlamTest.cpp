// The object SLAM (§7): the pose graph on synthetic factors with known truth, a wrong pairing
// against the robust loss, a loop closure after a long transit out of view, the trajectory's
// scores on analytic cases.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "pipescan/core/Random.hpp"
#include "pipescan/recognition/scoring/TrajectoryScore.hpp"
#include "pipescan/recognition/slam/ObjectSlam.hpp"
#include "pipescan/recognition/slam/PoseGraph.hpp"

namespace pipescan {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using namespace recognition;

// Eight objects of a structure, irregularly spaced (Eq. 2 needs distinct distances).
const std::vector<Vector3d> kObjects = {{0, 0, 0.3},      {0.6, 0.1, 0.3},  {0.9, 0.8, 0.5},
                                        {0.2, 1.1, 0.3},  {-0.5, 0.7, 0.9}, {-0.4, -0.6, 0.3},
                                        {1.3, -0.3, 0.7}, {0.5, 0.5, 1.1}};

// The scanner on a circle of radius `radius_m` around the structure, 2 m up, looking at its
// centre (z optical axis), at `angle_rad`.
Isometry3d orbitPose(double angle_rad, double radius_m = 2.0) {
  const Vector3d eye(radius_m * std::cos(angle_rad), radius_m * std::sin(angle_rad), 2.0);
  const Vector3d z = (Vector3d(0.3, 0.3, 0.5) - eye).normalized();
  const Vector3d x = z.cross(Vector3d::UnitZ()).normalized();
  Isometry3d T = Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

Vector3d noise(core::Rng& rng, double sigma) {
  return sigma * Vector3d(rng.normal(), rng.normal(), rng.normal());
}

// A mission as the closed loop sees it: true poses, navigation poses that drift by `drift`
// per scan (a DVL bias, world frame), the objects each scan sees with 1 cm of error.
struct Mission {
  std::vector<Isometry3d> T_true;
  std::vector<ScanObjects> scans;
};

void addScan(Mission& m, const Isometry3d& T_true, const Vector3d& nav_error, bool sees,
             core::Rng& rng, double t_s, double lost_s = 0) {
  ScanObjects s;
  s.T_world_scanner_nav = T_true;
  s.T_world_scanner_nav.translation() += nav_error;
  s.t_s = t_s;
  s.dvl_lost_s = lost_s;
  if (sees)
    for (const Vector3d& p : kObjects)
      s.positions.push_back(T_true.inverse() * p + noise(rng, 0.01));
  m.T_true.push_back(T_true);
  m.scans.push_back(s);
}

TEST(PoseGraph, NoisyOdometryAndObservationsConvergeToTheTruthWithinTheNoise) {
  core::Rng rng(7);
  const int n = 24;
  PoseGraph g;
  std::vector<Isometry3d> truth, nav;
  Vector3d drift = Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    truth.push_back(orbitPose(0.12 * k));
    if (k > 0)
      drift += Vector3d(0.01, -0.006, 0) + noise(rng, 0.01).cwiseProduct(Vector3d(1, 1, 0));
    Isometry3d T = truth.back();
    T.translation() += drift;
    nav.push_back(T);
  }
  for (int k = 0; k < n; ++k) g.addScan(nav[k]);
  for (const Vector3d& p : kObjects) g.addObject(p + noise(rng, 0.2));
  for (int k = 1; k < n; ++k) g.addMotion(k - 1, k, nav[k - 1].inverse() * nav[k], {0.015, 0.005});
  for (int k = 0; k < n; ++k)
    for (std::size_t j = 0; j < kObjects.size(); ++j)
      g.addObservation(k, static_cast<int>(j), truth[k].inverse() * kObjects[j] + noise(rng, 0.01),
                       0.01);
  g.solve(0, true);
  std::vector<Isometry3d> solved;
  for (int k = 0; k < n; ++k) solved.push_back(g.scanPose(k));
  const TrajectoryErrors before = scoreTrajectory(nav, truth),
                         after = scoreTrajectory(solved, truth);
  // Dead reckoning ends some 25 cm off. The map hangs on the anchor scan's 8 observations of
  // 1 cm error per axis: as a rigid body it is off by about 1 cm / sqrt(8) per axis in
  // translation and as much again from its rotation (0.7 m spread), some 1 cm in all; 2.5 cm
  // is beyond three of those sigmas.
  EXPECT_GT(before.ate_max_m, 0.15);
  EXPECT_LT(after.ate_rmse_m, 0.02) << "dead reckoning: " << before.ate_rmse_m;
  for (std::size_t j = 0; j < kObjects.size(); ++j)
    EXPECT_LT((g.objectPosition(static_cast<int>(j)) - kObjects[j]).norm(), 0.025) << j;
  // Covariances: the anchor is exact, every other scan's sigma small and positive.
  const auto sigma = g.positionSigmas();
  ASSERT_EQ(sigma.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(sigma[0].norm(), 0.0);
  for (int k = 1; k < n; ++k) EXPECT_TRUE(sigma[k].minCoeff() > 0 && sigma[k].maxCoeff() < 0.02);
}

TEST(PoseGraph, AWrongPairingIsOutvotedByTheRobustLossAndStandsOutByItsResidual) {
  core::Rng rng(3);
  PoseGraph g;
  std::vector<Isometry3d> truth;
  for (int k = 0; k < 10; ++k) {
    truth.push_back(orbitPose(0.15 * k));
    g.addScan(truth.back());
  }
  for (const Vector3d& p : kObjects) g.addObject(p);
  for (int k = 1; k < 10; ++k)
    g.addMotion(k - 1, k, truth[k - 1].inverse() * truth[k], {0.02, 0.005});
  std::vector<int> right;
  for (int k = 0; k < 10; ++k)
    for (std::size_t j = 0; j < kObjects.size(); ++j)
      right.push_back(g.addObservation(k, static_cast<int>(j),
                                       truth[k].inverse() * kObjects[j] + noise(rng, 0.01), 0.01));
  g.solve(0, true);
  std::vector<Vector3d> without;
  for (std::size_t j = 0; j < kObjects.size(); ++j) without.push_back(g.objectPosition(j));
  const Isometry3d T6 = g.scanPose(6);
  // Scan 6 pairs its view of object 2 with object 3 (0.7 m away): a wrong pairing. Cauchy's
  // loss leaves it a pull of a few hundredths of a right one's: the map moves by under 2 mm.
  const int wrong = g.addObservation(6, 3, truth[6].inverse() * kObjects[2], 0.01);
  g.solve(0, true);
  EXPECT_GT(g.observationChi2(wrong), 16.27 * 100);
  int over = 0;
  for (int f : right) over += g.observationChi2(f) > 16.27;
  EXPECT_EQ(over, 0);
  EXPECT_LT((g.scanPose(6).translation() - T6.translation()).norm(), 0.002);
  for (std::size_t j = 0; j < kObjects.size(); ++j)
    EXPECT_LT((g.objectPosition(j) - without[j]).norm(), 0.002) << j;
  // Undone, the graph has no trace of it (to the solver's tolerance: microns).
  g.removeObservation(wrong);
  g.solve(0, true);
  for (std::size_t j = 0; j < kObjects.size(); ++j)
    EXPECT_LT((g.objectPosition(j) - without[j]).norm(), 1e-4) << j;
}

TEST(PoseGraph, AConstantDvlBiasIsMeasuredAcrossAGapOutOfView) {
  // 26 scans 4.5 s apart: objects seen in the first and last three only; odometry that drifts
  // by a scanner-frame velocity bias of 1 cm/s (45 mm a scan, 0.9 m over the gap).
  const Vector3d bias(0.008, -0.006, 0);
  const double dt = 4.5;
  std::vector<Isometry3d> truth;
  for (int k = 0; k < 26; ++k) truth.push_back(orbitPose(0.05 * k));
  auto solve = [&](bool estimate, Vector3d& bias_out) {
    core::Rng rng(9);
    PoseGraph g;
    if (estimate) g.addVelocityBias(0.01);
    for (const auto& T : truth) g.addScan(T);  // started at the truth: only the factors differ
    for (const Vector3d& p : kObjects) g.addObject(p);
    for (int k = 1; k < 26; ++k) {
      Isometry3d T = truth[k - 1].inverse() * truth[k];
      T.translation() += 0.5 * dt * (Eigen::Matrix3d::Identity() + T.rotation()) * bias;
      g.addMotion(k - 1, k, T, {estimate ? 0.005 : 0.05, 0.005}, dt);
      g.addPrior(k, {Eigen::Quaterniond(truth[k].rotation()), truth[k].translation().z(), 0.002,
                     0.003, 0.01});
    }
    for (int k : {0, 1, 2, 23, 24, 25})
      for (std::size_t j = 0; j < kObjects.size(); ++j)
        g.addObservation(k, static_cast<int>(j),
                         truth[k].inverse() * kObjects[j] + noise(rng, 0.01), 0.01);
    g.solve(0, true);
    bias_out = g.velocityBias();
    std::vector<Isometry3d> solved;
    for (int k = 0; k < 26; ++k) solved.push_back(g.scanPose(k));
    return scoreTrajectory(solved, truth);
  };
  Vector3d measured, none;
  const TrajectoryErrors with = solve(true, measured), without = solve(false, none);
  EXPECT_EQ(none, Vector3d::Zero());
  // The gap's 0.9 m are measured to a few mm/s ... (x and y: the scanner looks down 25 deg, the
  // pressure sensor holds z)
  EXPECT_LT((measured - bias).head<2>().norm(), 0.002) << measured.transpose();
  // ... and the scans in the gap follow (1 cm off at worst). Without the bias node the graph
  // spreads the gap's misclosure over the motions as if it were noise; the bias turns with the
  // scanner along the orbit, so that misses the middle by some 13 cm.
  EXPECT_LT(with.ate_max_m, 0.03);
  EXPECT_GT(without.ate_max_m, 0.1) << without.ate_max_m << " " << with.ate_max_m;
}

// Eight scans around the structure, 50 scans of transit out of view while the DVL has lost
// bottom lock (navigation drifts 1 m), and eight more around it again.
Mission loopMission(std::uint64_t seed) {
  core::Rng rng(seed);
  Mission m;
  double t = 0;
  for (int k = 0; k < 8; ++k, t += 4.5)
    addScan(m, orbitPose(0.15 * k), Vector3d::Zero(), true, rng, t);
  for (int k = 0; k < 50; ++k, t += 4.5) {
    const double f = (k + 1) / 50.0;
    addScan(m, orbitPose(1.2 + 0.1 * k, 6.0), Vector3d(0.8, -0.6, 0) * f, false, rng, t, 4.5);
  }
  for (int k = 0; k < 8; ++k, t += 4.5)
    addScan(m, orbitPose(6.0 + 0.15 * k), Vector3d(0.8, -0.6, 0), true, rng, t);
  return m;
}

TEST(ObjectSlam, ALoopClosureAfterFiftyScansOutOfViewRemovesAOneMetreDrift) {
  const Mission m = loopMission(11);
  const SlamResult slam = runObjectSlam(m.scans);
  // One track per object: the second visit closed the loop instead of mapping the structure
  // again 1 m away.
  EXPECT_EQ(slam.tracking.tracks.size(), kObjects.size());
  for (const Track& t : slam.tracking.tracks) EXPECT_EQ(t.observations.size(), 16u);
  const TrajectoryErrors nav = scoreTrajectory(
      [&] {
        std::vector<Isometry3d> v;
        for (const auto& s : m.scans) v.push_back(s.T_world_scanner_nav);
        return v;
      }(),
      m.T_true);
  const TrajectoryErrors e = scoreTrajectory(slam.tracking.T_map_scanner, m.T_true);
  EXPECT_NEAR(nav.ate_max_m, 1.0, 1e-9);
  // The scans of the second visit are placed by the objects, not by the drifted navigation.
  for (std::size_t k = 58; k < m.scans.size(); ++k) EXPECT_LT(e.ate_m[k], 0.02) << k;
  for (std::size_t k = 0; k < 8; ++k) EXPECT_LT(e.ate_m[k], 0.02) << k;
  for (std::size_t j = 0; j < kObjects.size(); ++j) {
    const Vector3d p = slam.tracking.tracks[j].position_map;
    EXPECT_LT((p - kObjects[j]).norm(), 0.01) << j;
  }
}

TEST(ObjectSlam, TheSameMissionGivesTheSameBytes) {
  const Mission m = loopMission(5);
  const SlamResult a = runObjectSlam(m.scans), b = runObjectSlam(m.scans);
  ASSERT_EQ(a.tracking.T_map_scanner.size(), b.tracking.T_map_scanner.size());
  for (std::size_t k = 0; k < a.tracking.T_map_scanner.size(); ++k)
    EXPECT_EQ(std::memcmp(a.tracking.T_map_scanner[k].data(), b.tracking.T_map_scanner[k].data(),
                          16 * sizeof(double)),
              0);
  EXPECT_EQ(a.tracking.track_of, b.tracking.track_of);
}

TEST(TrajectoryScore, ARigidOffsetIsAllErrorUnalignedAndNoneAligned) {
  std::vector<Isometry3d> truth, est;
  Isometry3d offset = Isometry3d::Identity();
  offset.linear() = Eigen::AngleAxisd(0.2, Vector3d::UnitZ()).toRotationMatrix();
  offset.translation() = Vector3d(0.3, 0.4, 0);
  for (int k = 0; k < 12; ++k) {
    truth.push_back(orbitPose(0.3 * k));
    est.push_back(offset * truth.back());
  }
  const TrajectoryErrors e = scoreTrajectory(est, truth);
  EXPECT_GT(e.ate_rmse_m, 0.4);
  EXPECT_LT(e.ate_aligned_rmse_m, 1e-9);
  EXPECT_LT(e.rpe_rmse_m, 1e-9);  // relative motions are unchanged by a rigid offset
  EXPECT_LT(e.rpe_rmse_rad, 1e-9);
}

}  // namespace
}  // namespace pipescan
