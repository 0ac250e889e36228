// Pipe detection (§2.3, Algorithm 1) and the steps after it, on synthetic cylinders with known
// axes, fittings and gaps.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <set>

#include "../../recognition/src/scan/PipeSteps.hpp"
#include "../TestUtil.hpp"
#include "../support/FlatDatabase.hpp"
#include "SyntheticClouds.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/recognition/confusion/Confusion.hpp"
#include "pipescan/recognition/database/Classifier.hpp"
#include "pipescan/recognition/scan/Pipes.hpp"
#include "pipescan/recognition/scan/Planes.hpp"
#include "pipescan/recognition/scan/ScanPipeline.hpp"
#include "pipescan/recognition/scan/Segmentation.hpp"
#include "pipescan/recognition/scan/ViewCrop.hpp"
#include "pipescan/sim/mission/ObjectViews.hpp"

namespace pipescan::test {
namespace {

using recognition::Pipe;
using recognition::Points;
namespace fs = std::filesystem;

TEST(Pipes, NoisyCylinderGivesItsAxisRadiusAndEnds) {
  std::mt19937 rng(5);
  Points points;
  const Eigen::Vector3f a(-0.4f, 0.1f, 2.8f), b(0.3f, -0.2f, 3.1f);
  addCylinder(points, a, b, 0.032f, 0.004f, 0.001f, rng);
  std::vector<std::size_t> all(points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  const auto result = recognition::detectPipes(points, all);
  ASSERT_EQ(result.pipes.size(), 1u);
  const Pipe& p = result.pipes[0];
  // Half a cylinder with 1 mm noise: RANSAC's refined radius within 3 mm, the axis within
  // 2 degrees and 5 mm, the extremities within 2 cm (the band's reach along the axis).
  EXPECT_NEAR(p.radius, 0.032f, 0.003f);
  EXPECT_GT(std::abs(p.direction.dot((b - a).normalized())), std::cos(0.035f));
  EXPECT_LT(recognition::axisDistance(p, a), 0.005f);
  EXPECT_LT(recognition::axisDistance(p, b), 0.005f);
  const float e0 = std::min((p.ends[0] - a).norm(), (p.ends[1] - a).norm());
  const float e1 = std::min((p.ends[0] - b).norm(), (p.ends[1] - b).norm());
  EXPECT_LT(e0, 0.02f);
  EXPECT_LT(e1, 0.02f);
  EXPECT_GT(p.inliers.size(), 0.95 * points.size());
}

TEST(Pipes, MergedPipeIsCutWhereItsInliersStandProud) {
  // One merged "pipe" along x: 32 mm surface on both sides, 4 cm of 38.5 mm socket in the
  // middle among its inliers (a fitting taken for a pipe and joined by Algorithm 1).
  Points points;
  Pipe merged = pipeBetween({-0.5f, 0, 3}, {0.5f, 0, 3});
  for (float x = -0.5f; x <= 0.5f; x += 0.004f)
    for (float phi = -1.2f; phi <= 1.2f; phi += 0.1f) {
      const float r = std::abs(x) < 0.02f ? 0.0385f : 0.032f;
      merged.inliers.push_back(points.size());
      points.emplace_back(x, r * std::sin(phi), 3.0f - r * std::cos(phi));
    }
  // A lone 4 cm socket is shorter than any fitting; pieces that close are joined again
  // (tested below), so the join is off here.
  recognition::PipeConfig config;
  config.cuts.piece_join_gap_m = 0;
  const auto pieces = recognition::pipes::splitAtFittings(merged, points, config);
  ASSERT_EQ(pieces.size(), 2u);
  std::size_t kept = 0;
  for (const Pipe& p : pieces) {
    const auto [x0, x1] = xSpan(p);
    // Each piece stops at the socket (within one 1 cm slice) and none crosses it.
    EXPECT_TRUE(x1 < -0.01f || x0 > 0.01f) << x0 << " .. " << x1;
    EXPECT_GT(x1 - x0, 0.46f);
    kept += p.inliers.size();
    for (std::size_t i : p.inliers) EXPECT_GE(std::abs(points[i].x()), 0.01f);
  }
  EXPECT_LT(kept, merged.inliers.size());
  // The same pipe without the socket stays whole, every inlier kept.
  Points plain_points;
  Pipe plain = pipeBetween({-0.5f, 0, 3}, {0.5f, 0, 3});
  for (const auto& p : points) {
    const float r = std::hypot(p.y(), p.z() - 3.0f), s = 0.032f / r;
    plain.inliers.push_back(plain_points.size());
    plain_points.emplace_back(p.x(), p.y() * s, 3.0f + (p.z() - 3.0f) * s);
  }
  const auto whole = recognition::pipes::splitAtFittings(plain, plain_points);
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_EQ(whole[0].inliers.size(), plain.inliers.size());
}

// How many pipes splitAtFittings makes of noisyRevolution's points (1 mm noise).
template <typename Radius>
std::size_t piecesOfRevolution(float x0, float x1, Radius radius, std::mt19937& rng) {
  Points points;
  const Pipe merged = noisyRevolution(points, x0, x1, radius, 0.001f, rng);
  return recognition::pipes::splitAtFittings(merged, points).size();
}

TEST(Pipes, MergedPipeIsCutWhereTheSurfaceUnderItsAxisSteps) {
  // An axis fitted through a 12 cm pipe and the R-Tee's body beside it together (as in
  // missions around random structures): the tee's 25 cm hold most slices, so they set the
  // surface the proud test compares with, and the pipe's points lie 3 mm inside it. Nothing
  // stands proud; only the step shows where the pipe ends. 1 mm noise: each 3 cm window's
  // median is known to 0.1 mm, so the step stands far out of it.
  std::mt19937 rng(7);
  Points points;
  const Pipe merged = noisyRevolution(
      points, -0.12f, 0.25f, [](float x) { return x < 0 ? 0.032f : 0.035f; }, 0.001f, rng);
  const auto pieces = recognition::pipes::splitAtFittings(merged, points);
  ASSERT_EQ(pieces.size(), 2u);
  std::size_t kept = 0;
  for (const Pipe& p : pieces) {
    const auto [x0, x1] = xSpan(p);
    // Each piece stays on its side of the step, to within one 1 cm slice.
    EXPECT_TRUE(x1 < 0.01f || x0 > -0.01f) << x0 << " .. " << x1;
    kept += p.inliers.size();
  }
  EXPECT_EQ(kept, merged.inliers.size());  // a step is a cut, not a proud slice: no point left
  // Off, the same points stay one pipe.
  recognition::PipeConfig off;
  off.cuts.jump_m = 0;
  EXPECT_EQ(recognition::pipes::splitAtFittings(merged, points, off).size(), 1u);

  // One surface with the same noise: whole.
  Points plain_points;
  const Pipe plain = noisyRevolution(
      plain_points, -0.3f, 0.3f, [](float) { return 0.032f; }, 0.001f, rng);
  const auto whole = recognition::pipes::splitAtFittings(plain, plain_points);
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_EQ(whole[0].inliers.size(), plain.inliers.size());
  // A 2.5 mm step with 30 cm of pipe on either side (a scan's skew while moving): whole too.
  Points skew_points;
  const Pipe skewed = noisyRevolution(
      skew_points, -0.3f, 0.3f, [](float x) { return x < 0 ? 0.032f : 0.0345f; }, 0.001f, rng);
  EXPECT_EQ(recognition::pipes::splitAtFittings(skewed, skew_points).size(), 1u);
  recognition::PipeConfig any_side;
  any_side.cuts.step_long_side_m = 0;
  EXPECT_EQ(recognition::pipes::splitAtFittings(skewed, skew_points, any_side).size(), 2u);

  // A pipe whose surface sinks 2.5 mm under the axis for 10 cm (a far pipe's noise and skew):
  // two steps, but pipe-sized on every side, so one pipe; cut in three with the rejoin off.
  Points dip_points;
  const Pipe dipped = noisyRevolution(
      dip_points, -0.2f, 0.2f, [](float x) { return std::abs(x) < 0.05f ? 0.0295f : 0.032f; },
      0.001f, rng);
  const auto one = recognition::pipes::splitAtFittings(dipped, dip_points);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].inliers.size(), dipped.inliers.size());
  recognition::PipeConfig keep_cuts;
  keep_cuts.cuts.step_rejoin_radius_m = 0;
  EXPECT_EQ(recognition::pipes::splitAtFittings(dipped, dip_points, keep_cuts).size(), 3u);
}

TEST(Pipes, PipeTheMergedAxisMissesBeyondAFittingStaysAndSocketsGo) {
  // A merged axis fitted on one side of a fitting misses the pipe on the other: from x = 0.15
  // the pipe's axis lies 5 mm nearer the sensor (a scan's skew), so 35 cm of it stand proud.
  // Its own circle fit is 32 mm: pipe, kept whole. 1 mm noise.
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 0.001f);
  Points points;
  Pipe merged = pipeBetween({-0.3f, 0, 3}, {0.5f, 0, 3});
  for (float x = -0.3f; x <= 0.5f; x += 0.004f)
    for (float phi = -1.2f; phi <= 1.2f; phi += 0.1f) {
      const float r = 0.032f + noise(rng), z0 = x > 0.15f ? 2.995f : 3.0f;
      merged.inliers.push_back(points.size());
      points.emplace_back(x, r * std::sin(phi), z0 - r * std::cos(phi));
    }
  const auto whole = recognition::pipes::splitAtFittings(merged, points);
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_EQ(whole[0].inliers.size(), merged.inliers.size());
  // Without the refit the proud 35 cm are cut away.
  recognition::PipeConfig cut;
  cut.cuts.proud_refit_min_m = 0;
  const auto short_pipe = recognition::pipes::splitAtFittings(merged, points, cut);
  ASSERT_EQ(short_pipe.size(), 1u);
  EXPECT_LT(xSpan(short_pipe[0]).second, 0.16f);

  // A socket as long (the Butterfly-Valve's adapters are 8 cm) fits 38.5 mm: still cut.
  Points socket_points;
  const Pipe socketed = noisyRevolution(
      socket_points, -0.3f, 0.3f, [](float x) { return x > 0.2f ? 0.0385f : 0.032f; }, 0.001f, rng);
  const auto pieces = recognition::pipes::splitAtFittings(socketed, socket_points);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_LT(xSpan(pieces[0]).second, 0.21f);
}

TEST(Pipes, PiecesCloserThanAFittingAreOnePipe) {
  // 3 cm standing proud between two 25 cm pieces of one pipe (where a support's leg meets
  // it): shorter than any fitting, so one pipe again, without the proud points.
  std::mt19937 rng(5);
  Points points;
  const auto radius = [](float x) { return std::abs(x) < 0.015f ? 0.0385f : 0.032f; };
  const Pipe merged = noisyRevolution(points, -0.26f, 0.26f, radius, 0.001f, rng);
  const auto one = recognition::pipes::splitAtFittings(merged, points);
  ASSERT_EQ(one.size(), 1u);
  for (std::size_t i : one[0].inliers) EXPECT_GE(std::abs(points[i].x()), 0.01f);
  const auto [x0, x1] = xSpan(one[0]);
  EXPECT_LT(x0, -0.25f);
  EXPECT_GT(x1, 0.25f);
  recognition::PipeConfig no_join;
  no_join.cuts.piece_join_gap_m = 0;
  EXPECT_EQ(recognition::pipes::splitAtFittings(merged, points, no_join).size(), 2u);
  // A fitting's run apart (the R-Tee's sockets hold its pipes' ends 8 cm apart): two pipes.
  // Pieces shorter than a pipe (a fitting's socket between them) are not joined either.
  const auto socket = [](float half) {
    return [half](float x) { return std::abs(x) < half ? 0.0385f : 0.032f; };
  };
  EXPECT_EQ(piecesOfRevolution(-0.3f, 0.3f, socket(0.04f), rng), 2u);
  EXPECT_EQ(piecesOfRevolution(-0.08f, 0.08f, socket(0.015f), rng), 2u);
  // An R-Tee's run between two 25 cm pipes: its sockets (4 cm) stand proud, and of the 9 cm
  // of run between them only a third of the points lie within the point band (the run stands
  // 3 mm proud of the pipes), 190 or so: too few for a pipe of its own, so it joins neither.
  const auto tee = [](float x) {
    const float a = std::abs(x);
    return a < 0.045f ? 0.033f : a < 0.085f ? 0.0385f : 0.032f;
  };
  Pipe run = noisyRevolution(points, -0.33f, 0.33f, tee, 0.001f, rng);
  std::vector<std::size_t> band;
  for (std::size_t k = 0; k < run.inliers.size(); ++k)
    if (std::abs(points[run.inliers[k]].x()) >= 0.045f || k % 3 == 0)
      band.push_back(run.inliers[k]);
  run.inliers = band;
  // Whether a piece holds both run points and pipe points.
  const auto mixed = [&](const std::vector<Pipe>& pieces) {
    return std::any_of(pieces.begin(), pieces.end(), [&](const Pipe& p) {
      bool in_run = false, in_pipe = false;
      for (std::size_t i : p.inliers) {
        in_run |= std::abs(points[i].x()) < 0.045f;
        in_pipe |= std::abs(points[i].x()) > 0.085f;
      }
      return in_run && in_pipe;
    });
  };
  EXPECT_FALSE(mixed(recognition::pipes::splitAtFittings(run, points)));
  // Any piece long enough counting (as before): the run joins a pipe.
  recognition::PipeConfig any_piece;
  any_piece.min_points = 0;
  EXPECT_TRUE(mixed(recognition::pipes::splitAtFittings(run, points, any_piece)));
}

TEST(Pipes, EndsWalkUpToTheSocketAndTheInteriorTakesItsNoisyPoints) {
  // A pipe 0.5 m long whose detection stopped 6 cm short of its far end, where a socket
  // (6.5 mm proud, 4 cm long) and then the object begin; a few of its interior points stand
  // 7 mm proud (the
  // scanner's outward tail). The end walks to the socket (within a 1 cm slice) without taking
  // the socket's or the object's points; the interior takes the proud points.
  std::mt19937 rng(9);
  Points points;
  const Eigen::Vector3f a(-0.25f, 0.0f, 3.0f), b(0.25f, 0.0f, 3.0f), s(0.29f, 0.0f, 3.0f);
  addCylinder(points, a, b, 0.032f, 0.004f, 0.0005f, rng);
  const std::size_t pipe_points = points.size();
  addCylinder(points, b, s, 0.0385f, 0.004f, 0.0005f, rng);  // the socket
  // Beyond the socket the object goes on at about the pipe's radius: the walk must have
  // stopped at the socket to leave it alone.
  addCylinder(points, s, Eigen::Vector3f(0.33f, 0, 3), 0.032f, 0.004f, 0.0005f, rng);
  const std::size_t proud_begin = points.size();
  addCylinder(points, Eigen::Vector3f(-0.1f, 0, 3), Eigen::Vector3f(0.0f, 0, 3), 0.039f, 0.02f,
              0.0f, rng);
  std::vector<std::size_t> all(points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  const Eigen::Vector3f short_end = b - Eigen::Vector3f(0.06f, 0, 0);
  Pipe p = pipeBetween(a, short_end);
  for (std::size_t i = 0; i < pipe_points; ++i)
    if (points[i].x() <= short_end.x()) p.inliers.push_back(i);
  std::vector<Pipe> pipes = {p};
  recognition::PipeConfig config;
  config.ends.max_extension_m = 0.15;  // off by default: see PipeConfig
  recognition::pipes::absorbInterior(pipes, points, all, config);
  recognition::pipes::extendToFittings(pipes, points, all, config);
  const Pipe& q = pipes[0];
  EXPECT_NEAR(std::max(q.ends[0].x(), q.ends[1].x()), b.x(), 0.012f);
  std::size_t socket_taken = 0, proud_taken = 0;
  for (std::size_t i : q.inliers) {
    socket_taken += i >= pipe_points && i < proud_begin;
    proud_taken += i >= proud_begin;
  }
  EXPECT_EQ(socket_taken, 0u);
  EXPECT_EQ(proud_taken, points.size() - proud_begin);
  EXPECT_GT(q.inliers.size(), 0.98 * pipe_points);
}

// Two pieces of one pipe along x at 3 m, 12 cm apart, a wall 0.5 m behind, and in the gap:
// nothing (the wall seen through it), a plate 0.5 m in front hiding it, the pipe's own
// surface (points no piece holds), or a socket (38.5 mm).
enum class InGap { kNothing, kOccluder, kPipe, kSocket };

struct GapScene {
  Points points;
  std::vector<Pipe> pipes;
  std::vector<std::size_t> candidates;     // all but the wall
  std::size_t gap_begin = 0, gap_end = 0;  // the points put in the gap
};

// `sigma`: the points' noise, m; `carried`: how far the two pipes' axes lie from their points
// (as a merge's best supported detection leaves the pieces cut from it), m.
GapScene gapScene(InGap in_gap, float sigma = 0.001f,
                  const Eigen::Vector3f& carried = Eigen::Vector3f::Zero()) {
  std::mt19937 rng(13);
  GapScene g;
  const float r = 0.032f, z = 3.0f, half = 0.06f;
  for (const auto& [x0, x1] : {std::pair{-0.5f, -half}, std::pair{half, 0.5f}}) {
    Pipe p = pipeBetween({x0, 0, z}, {x1, 0, z});
    const std::size_t begin = g.points.size();
    addCylinder(g.points, p.ends[0], p.ends[1], r, 0.004f, sigma, rng);
    for (std::size_t i = begin; i < g.points.size(); ++i) p.inliers.push_back(i);
    p.point += carried;
    for (auto& e : p.ends) e += carried;
    g.pipes.push_back(p);
  }
  g.gap_begin = g.points.size();
  if (in_gap == InGap::kPipe || in_gap == InGap::kSocket)
    addCylinder(g.points, {-half, 0, z}, {half, 0, z}, in_gap == InGap::kPipe ? r : 0.0385f, 0.004f,
                sigma, rng);
  const float plate_z = 2.5f, plate_half = half * plate_z / z;  // it hides the gap exactly
  if (in_gap == InGap::kOccluder)
    for (float x = -plate_half; x <= plate_half; x += 0.004f)
      for (float y = -0.1f; y <= 0.1f; y += 0.004f) g.points.emplace_back(x, y, plate_z);
  g.gap_end = g.points.size();
  for (std::size_t i = 0; i < g.points.size(); ++i) g.candidates.push_back(i);
  // The wall where neither the pipe (in the gap only when there is one) nor the plate hides it.
  const float wall_z = z + 0.5f;
  for (float x = -0.6f; x <= 0.6f; x += 0.005f)
    for (float y = -0.3f; y <= 0.3f; y += 0.005f) {
      const float xp = x * z / wall_z, yp = y * z / wall_z;  // the ray at the pipe's depth
      const bool pipe_there =
          std::abs(yp) < r && std::abs(xp) < 0.5f &&
          (std::abs(xp) >= half || in_gap == InGap::kPipe || in_gap == InGap::kSocket);
      const bool plate_there = in_gap == InGap::kOccluder &&
                               std::abs(x * plate_z / wall_z) <= plate_half &&
                               std::abs(y * plate_z / wall_z) <= 0.1f;
      if (!pipe_there && !plate_there) g.points.emplace_back(x, y, wall_z);
    }
  return g;
}

TEST(Pipes, GapHiddenByAnOccluderOrFullOfPipeIsBridgedAndOthersAreNot) {
  // Hidden behind a plate: one pipe across. The rays through the gap reach the wall, or
  // meet a socket there: two pipes (a valve's, a tee's sockets hold their pipes apart).
  for (InGap in_gap : {InGap::kOccluder, InGap::kPipe, InGap::kNothing, InGap::kSocket}) {
    GapScene g = gapScene(in_gap);
    const std::size_t held = g.pipes[0].inliers.size() + g.pipes[1].inliers.size();
    recognition::pipes::bridgeGaps(g.pipes, g.points, g.candidates);
    const bool bridged = in_gap == InGap::kOccluder || in_gap == InGap::kPipe;
    ASSERT_EQ(g.pipes.size(), bridged ? 1u : 2u) << static_cast<int>(in_gap);
    if (!bridged) continue;
    const auto [x0, x1] = xSpan(g.pipes[0]);
    EXPECT_NEAR(x0, -0.5f, 0.01f);
    EXPECT_NEAR(x1, 0.5f, 0.01f);
    // The pipe's own points in the gap join it (all but the 2 % of its noise beyond the
    // point band); a plate's points never do.
    const std::size_t taken = g.pipes[0].inliers.size() - held;
    if (in_gap == InGap::kPipe)
      EXPECT_GT(taken, 0.9 * (g.gap_end - g.gap_begin));
    else
      EXPECT_EQ(taken, 0u);
  }
  // The gap full of pipe, but a third pipe's end 7 cm from it, its axis through the gap (a
  // tee's branch): the tee sits there, two pipes.
  {
    GapScene g = gapScene(InGap::kPipe);
    std::mt19937 rng(17);
    Pipe branch = pipeBetween({0, 0.07f, 3}, {0, 0.4f, 3});
    const std::size_t begin = g.points.size();
    addCylinder(g.points, branch.ends[0], branch.ends[1], 0.032f, 0.004f, 0.001f, rng);
    for (std::size_t i = begin; i < g.points.size(); ++i) branch.inliers.push_back(i);
    g.pipes.push_back(branch);
    recognition::pipes::bridgeGaps(g.pipes, g.points, g.candidates);
    EXPECT_EQ(g.pipes.size(), 3u);
  }
  // Off: never bridged.
  recognition::PipeConfig off;
  off.bridge.max_gap_m = 0;
  GapScene g = gapScene(InGap::kOccluder);
  recognition::pipes::bridgeGaps(g.pipes, g.points, g.candidates, off);
  EXPECT_EQ(g.pipes.size(), 2u);
}

TEST(Pipes, GapIsReadOnTheAxisFittedToBothPipesThroughTheScansNoise) {
  // Both pipes carry an axis 1.4 cm off their points, and the points are as noisy as a scan's
  // at 4 m (3 mm): read along the carried axis, the gap's pipe would stand 1 cm proud like a
  // socket, and no return would lie within 2 mm of it. Along the axis one pipe-sized cylinder
  // fits to both, the pipe in the gap is a pipe and the socket a socket.
  const Eigen::Vector3f carried(0, 0.012f, -0.007f);
  for (InGap in_gap : {InGap::kPipe, InGap::kSocket, InGap::kNothing}) {
    GapScene g = gapScene(in_gap, 0.003f, carried);
    recognition::pipes::bridgeGaps(g.pipes, g.points, g.candidates);
    const bool bridged = in_gap == InGap::kPipe;
    ASSERT_EQ(g.pipes.size(), bridged ? 1u : 2u) << static_cast<int>(in_gap);
    if (!bridged) continue;
    // The joined pipe lies on the fitted axis: within 2 mm of the true one at both ends (the
    // fit's error over some 15 000 points with 3 mm noise is well under a millimetre).
    for (const Eigen::Vector3f& end : {Eigen::Vector3f(-0.5f, 0, 3), Eigen::Vector3f(0.5f, 0, 3)})
      EXPECT_LT(recognition::axisDistance(g.pipes[0], end), 0.002f) << end.transpose();
  }
  // Two parallel pipes 2.5 cm apart (within Algorithm 1's 3 cm): no pipe-sized cylinder fits
  // both, so no gap between them is read at all.
  GapScene g = gapScene(InGap::kPipe);
  for (std::size_t i : g.pipes[1].inliers) g.points[i].y() += 0.025f;
  g.pipes[1].point.y() += 0.025f;
  for (auto& e : g.pipes[1].ends) e.y() += 0.025f;
  recognition::pipes::bridgeGaps(g.pipes, g.points, g.candidates);
  EXPECT_EQ(g.pipes.size(), 2u);
}

TEST(Pipes, APieceGetsItsOwnAxisWhereTheMergedOneMissesIt) {
  std::mt19937 rng(29);
  Points points;
  const Eigen::Vector3f a(-0.15f, 0.1f, 3.2f), b(0.15f, 0.1f, 3.2f);
  addCylinder(points, a, b, 0.032f, 0.004f, 0.002f, rng);
  Pipe truth = pipeBetween(a, b);
  for (std::size_t i = 0; i < points.size(); ++i) truth.inliers.push_back(i);
  // The merged axis 1.5 cm off and 2 degrees askew: the piece's own cylinder replaces it.
  Pipe piece = truth;
  piece.point += Eigen::Vector3f(0, 0.01f, 0.011f);
  piece.direction = Eigen::AngleAxisf(0.035f, Eigen::Vector3f::UnitZ()) * truth.direction;
  recognition::pipes::refitAxis(piece, points);
  EXPECT_LT(recognition::axisDistance(piece, a), 0.001f);
  EXPECT_LT(recognition::axisDistance(piece, b), 0.001f);
  EXPECT_NEAR(xSpan(piece).first, -0.15f, 0.005f);
  EXPECT_NEAR(xSpan(piece).second, 0.15f, 0.005f);
  // An axis within refit_offset_m of its points is kept as it is; one further off than
  // Algorithm 1's collinear offset (3 cm) is another pipe's and is kept too.
  for (const Eigen::Vector3f& off :
       {Eigen::Vector3f(0, 0.002f, 0), Eigen::Vector3f(0, 0.045f, 0)}) {
    Pipe kept = truth;
    kept.point += off;
    recognition::pipes::refitAxis(kept, points);
    EXPECT_EQ(kept.point, truth.point + off);
    EXPECT_EQ(kept.direction, truth.direction);
  }
}

TEST(Pipes, OverlappingCollinearRunsMergeAndParallelPipesStayApart) {
  const Points none;
  // Two detections of one pipe (Figure 4): collinear within 5 mm, overlapping by 5 cm.
  Pipe a = pipeBetween({0, 0, 3}, {0.5f, 0, 3});
  Pipe b = pipeBetween({0.45f, 0.004f, 3}, {0.9f, 0.004f, 3});
  // A parallel pipe 20 cm away, and a collinear one 20 cm beyond b's end (a valve between).
  Pipe c = pipeBetween({0, 0.2f, 3}, {0.9f, 0.2f, 3});
  Pipe d = pipeBetween({1.1f, 0, 3}, {1.5f, 0, 3});
  Points points;
  for (Pipe* p : {&a, &b, &c, &d})
    for (int k = 0; k <= 10; ++k) {
      p->inliers.push_back(points.size());
      points.push_back(p->ends[0] + 0.1f * k * (p->ends[1] - p->ends[0]));
    }
  const auto merged = recognition::pipes::mergePipes({a, b, c, d}, points);
  ASSERT_EQ(merged.size(), 3u);
  EXPECT_EQ(merged[0].inliers.size(), a.inliers.size() + b.inliers.size());
  EXPECT_NEAR(merged[0].length(), 0.9f, 1e-3f);
  EXPECT_EQ(merged[1].inliers, c.inliers);
  EXPECT_EQ(merged[2].inliers, d.inliers);
}

}  // namespace
}  // namespace pipescan::test
