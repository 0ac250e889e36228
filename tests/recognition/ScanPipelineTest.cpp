// The scan pipeline of §2.2 to §2.4 on synthetic clouds with known answers, and the
// `recognize` command on a simulated scan and on bad inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <set>

#include "../TestUtil.hpp"
#include "../support/FlatDatabase.hpp"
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

// The half of a cylinder (radius r, axis from a to b) that faces the sensor at the origin,
// sampled every `step` m, with Gaussian noise sigma per axis.
void addCylinder(Points& out, const Eigen::Vector3f& a, const Eigen::Vector3f& b, float r,
                 float step, float sigma, std::mt19937& rng) {
  std::normal_distribution<float> noise(0.0f, sigma);
  const Eigen::Vector3f axis = (b - a).normalized();
  const Eigen::Vector3f to_sensor = -(0.5f * (a + b));
  const Eigen::Vector3f u = (to_sensor - to_sensor.dot(axis) * axis).normalized();
  const Eigen::Vector3f v = axis.cross(u);
  const float length = (b - a).norm();
  for (float t = 0; t <= length; t += step)
    for (float phi = -1.4f; phi <= 1.4f; phi += step / r) {
      const Eigen::Vector3f p = a + t * axis + r * (std::cos(phi) * u + std::sin(phi) * v);
      out.emplace_back(p.x() + noise(rng), p.y() + noise(rng), p.z() + noise(rng));
    }
}

// A pipe's extent along x, its lower end first.
std::pair<float, float> xSpan(const Pipe& p) {
  return std::minmax(p.ends[0].x(), p.ends[1].x());
}

Pipe pipeBetween(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  Pipe p;
  p.direction = (b - a).normalized();
  p.point = 0.5f * (a + b);
  p.radius = 0.032f;
  p.ends = {a, b};
  return p;
}

TEST(Planes, NoisyFloorIsFoundAndRemovedWithoutThePipeAboveIt) {
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  Points points;
  // A floor 3 m ahead, tilted 0.2 rad, 3 x 3 m every 1 cm.
  const Eigen::Vector3f n = Eigen::Vector3f(0, std::sin(0.2f), -std::cos(0.2f));
  for (float x = -1.5f; x <= 1.5f; x += 0.01f)
    for (float y = -1.5f; y <= 1.5f; y += 0.01f) {
      const float z = 3.0f + y * std::tan(0.2f);
      points.emplace_back(x, y, z + noise(rng));
    }
  const std::size_t floor_points = points.size();
  // A pipe 0.3 m in front of the floor.
  addCylinder(points, {-0.5f, 0, 2.6f}, {0.5f, 0, 2.6f}, 0.032f, 0.004f, 0.001f, rng);
  const auto result = recognition::segmentPlanes(points);
  ASSERT_EQ(result.planes.size(), 1u);
  const Eigen::Vector4f c = result.planes[0].coefficients;
  // 3 mm noise over 90k points: the normal within 0.01 rad, the offset within 1 cm.
  EXPECT_GT(std::abs(c.head<3>().dot(n)), std::cos(0.01f)) << c.transpose();
  EXPECT_NEAR(std::abs(c[3]), 3.0f * std::cos(0.2f), 0.01f) << c.transpose();
  std::size_t floor_removed = 0, pipe_removed = 0;
  for (std::size_t i = 0; i < points.size(); ++i)
    (i < floor_points ? floor_removed : pipe_removed) += result.plane_of[i] >= 0;
  EXPECT_GT(floor_removed, 0.99 * floor_points);
  EXPECT_EQ(pipe_removed, 0u);
  EXPECT_EQ(result.remaining.size(), points.size() - floor_removed - pipe_removed);
}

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
  config.piece_join_gap_m = 0;
  const auto pieces = recognition::splitAtFittings(merged, points, config);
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
  const auto whole = recognition::splitAtFittings(plain, plain_points);
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_EQ(whole[0].inliers.size(), plain.inliers.size());
}

// Points on a surface of revolution about the x axis at (0, 0, 3), its radius `radius(x)`,
// facing the sensor at the origin, every 4 mm along x from x0 to x1, with radial Gaussian
// noise; all of them the inliers of one merged pipe along that axis.
template <typename Radius>
Pipe noisyRevolution(Points& points, float x0, float x1, Radius radius, float sigma,
                     std::mt19937& rng) {
  std::normal_distribution<float> noise(0.0f, sigma);
  Pipe merged = pipeBetween({x0, 0, 3}, {x1, 0, 3});
  for (float x = x0; x <= x1; x += 0.004f)
    for (float phi = -1.2f; phi <= 1.2f; phi += 0.1f) {
      const float r = radius(x) + noise(rng);
      merged.inliers.push_back(points.size());
      points.emplace_back(x, r * std::sin(phi), 3.0f - r * std::cos(phi));
    }
  return merged;
}

// How many pipes splitAtFittings makes of noisyRevolution's points (1 mm noise).
template <typename Radius>
std::size_t piecesOfRevolution(float x0, float x1, Radius radius, std::mt19937& rng) {
  Points points;
  const Pipe merged = noisyRevolution(points, x0, x1, radius, 0.001f, rng);
  return recognition::splitAtFittings(merged, points).size();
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
  const auto pieces = recognition::splitAtFittings(merged, points);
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
  off.fitting_jump_m = 0;
  EXPECT_EQ(recognition::splitAtFittings(merged, points, off).size(), 1u);

  // One surface with the same noise: whole.
  Points plain_points;
  const Pipe plain = noisyRevolution(
      plain_points, -0.3f, 0.3f, [](float) { return 0.032f; }, 0.001f, rng);
  const auto whole = recognition::splitAtFittings(plain, plain_points);
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_EQ(whole[0].inliers.size(), plain.inliers.size());
  // A 2.5 mm step with 30 cm of pipe on either side (a scan's skew while moving): whole too.
  Points skew_points;
  const Pipe skewed = noisyRevolution(
      skew_points, -0.3f, 0.3f, [](float x) { return x < 0 ? 0.032f : 0.0345f; }, 0.001f, rng);
  EXPECT_EQ(recognition::splitAtFittings(skewed, skew_points).size(), 1u);
  recognition::PipeConfig any_side;
  any_side.step_long_side_m = 0;
  EXPECT_EQ(recognition::splitAtFittings(skewed, skew_points, any_side).size(), 2u);

  // A pipe whose surface sinks 2.5 mm under the axis for 10 cm (a far pipe's noise and skew):
  // two steps, but pipe-sized on every side, so one pipe; cut in three with the rejoin off.
  Points dip_points;
  const Pipe dipped = noisyRevolution(
      dip_points, -0.2f, 0.2f, [](float x) { return std::abs(x) < 0.05f ? 0.0295f : 0.032f; },
      0.001f, rng);
  const auto one = recognition::splitAtFittings(dipped, dip_points);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].inliers.size(), dipped.inliers.size());
  recognition::PipeConfig keep_cuts;
  keep_cuts.step_rejoin_radius_m = 0;
  EXPECT_EQ(recognition::splitAtFittings(dipped, dip_points, keep_cuts).size(), 3u);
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
  const auto whole = recognition::splitAtFittings(merged, points);
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_EQ(whole[0].inliers.size(), merged.inliers.size());
  // Without the refit the proud 35 cm are cut away.
  recognition::PipeConfig cut;
  cut.proud_refit_min_m = 0;
  const auto short_pipe = recognition::splitAtFittings(merged, points, cut);
  ASSERT_EQ(short_pipe.size(), 1u);
  EXPECT_LT(xSpan(short_pipe[0]).second, 0.16f);

  // A socket as long (the Butterfly-Valve's adapters are 8 cm) fits 38.5 mm: still cut.
  Points socket_points;
  const Pipe socketed = noisyRevolution(
      socket_points, -0.3f, 0.3f, [](float x) { return x > 0.2f ? 0.0385f : 0.032f; }, 0.001f, rng);
  const auto pieces = recognition::splitAtFittings(socketed, socket_points);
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
  const auto one = recognition::splitAtFittings(merged, points);
  ASSERT_EQ(one.size(), 1u);
  for (std::size_t i : one[0].inliers) EXPECT_GE(std::abs(points[i].x()), 0.01f);
  const auto [x0, x1] = xSpan(one[0]);
  EXPECT_LT(x0, -0.25f);
  EXPECT_GT(x1, 0.25f);
  recognition::PipeConfig no_join;
  no_join.piece_join_gap_m = 0;
  EXPECT_EQ(recognition::splitAtFittings(merged, points, no_join).size(), 2u);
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
  EXPECT_FALSE(mixed(recognition::splitAtFittings(run, points)));
  // Any piece long enough counting (as before): the run joins a pipe.
  recognition::PipeConfig any_piece;
  any_piece.min_points = 0;
  EXPECT_TRUE(mixed(recognition::splitAtFittings(run, points, any_piece)));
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
  config.max_extension_m = 0.15;  // off by default: see PipeConfig
  recognition::absorbInterior(pipes, points, all, config);
  recognition::extendToFittings(pipes, points, all, config);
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
    recognition::bridgeGaps(g.pipes, g.points, g.candidates);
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
    recognition::bridgeGaps(g.pipes, g.points, g.candidates);
    EXPECT_EQ(g.pipes.size(), 3u);
  }
  // Off: never bridged.
  recognition::PipeConfig off;
  off.bridge_max_gap_m = 0;
  GapScene g = gapScene(InGap::kOccluder);
  recognition::bridgeGaps(g.pipes, g.points, g.candidates, off);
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
    recognition::bridgeGaps(g.pipes, g.points, g.candidates);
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
  recognition::bridgeGaps(g.pipes, g.points, g.candidates);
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
  recognition::refitAxis(piece, points);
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
    recognition::refitAxis(kept, points);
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
  const auto merged = recognition::mergePipes({a, b, c, d}, points);
  ASSERT_EQ(merged.size(), 3u);
  EXPECT_EQ(merged[0].inliers.size(), a.inliers.size() + b.inliers.size());
  EXPECT_NEAR(merged[0].length(), 0.9f, 1e-3f);
  EXPECT_EQ(merged[1].inliers, c.inliers);
  EXPECT_EQ(merged[2].inliers, d.inliers);
}

// Object points: a 6 x 6 x 6 cm block of points at `at`, every 5 mm.
void addBlock(Points& points, std::vector<std::size_t>& indices, const Eigen::Vector3f& at) {
  for (float x = -0.03f; x <= 0.03f; x += 0.005f)
    for (float y = -0.03f; y <= 0.03f; y += 0.005f)
      for (float z = -0.03f; z <= 0.03f; z += 0.005f) {
        indices.push_back(points.size());
        points.push_back(at + Eigen::Vector3f(x, y, z));
      }
}

TEST(Segmentation, TeeGivesOneCandidateWithThreePipesTwoCollinear) {
  const Eigen::Vector3f o(0.1f, -0.2f, 3.0f);
  // A tee's run along x (ports 9 cm out, pipes seen from 1 cm beyond), its branch along y.
  const std::vector<Pipe> pipes = {
      pipeBetween(o + Eigen::Vector3f(-0.6f, 0, 0), o + Eigen::Vector3f(-0.1f, 0, 0)),
      pipeBetween(o + Eigen::Vector3f(0.1f, 0.003f, 0), o + Eigen::Vector3f(0.5f, 0.003f, 0)),
      pipeBetween(o + Eigen::Vector3f(0, 0.08f, 0.002f), o + Eigen::Vector3f(0, 0.5f, 0.002f))};
  Points points;
  std::vector<std::size_t> remaining;
  addBlock(points, remaining, o);
  const auto objects = recognition::segmentObjects(points, remaining, pipes);
  ASSERT_EQ(objects.size(), 1u);
  const auto& c = objects[0];
  EXPECT_TRUE(c.at_intersection);
  EXPECT_EQ(c.pipes, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(c.collinear_pairs, 1);
  EXPECT_EQ(c.orthogonal_pairs, 2);
  EXPECT_EQ(c.group, core::Connectivity::kThreePipes);
  // The three pairwise intersections lie within 3 mm of o (the axes' offsets).
  EXPECT_LT((c.position - o).norm(), 0.005f) << c.position.transpose();
  EXPECT_EQ(c.crop.size(), remaining.size());
}

TEST(Segmentation, ElbowGivesTwoOrthogonalPipes) {
  const Eigen::Vector3f o(-0.3f, 0.1f, 2.5f);
  const std::vector<Pipe> pipes = {
      pipeBetween(o + Eigen::Vector3f(0.09f, 0, 0), o + Eigen::Vector3f(0.6f, 0, 0)),
      pipeBetween(o + Eigen::Vector3f(0, 0, 0.09f), o + Eigen::Vector3f(0, 0, 0.4f))};
  Points points;
  std::vector<std::size_t> remaining;
  addBlock(points, remaining, o);
  const auto objects = recognition::segmentObjects(points, remaining, pipes);
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].group, core::Connectivity::kTwoOrthogonal);
  EXPECT_EQ(objects[0].orthogonal_pairs, 1);
  EXPECT_LT((objects[0].position - o).norm(), 1e-3f);
  // Two pipes that cross far from both their ends are not connected (lines 10-13).
  const auto far = recognition::connected(pipeBetween({-1, 0, 3}, {-0.5f, 0, 3}),
                                          pipeBetween({0, 0.5f, 3}, {0, 1, 3}));
  EXPECT_FALSE(far.has_value());
}

TEST(Segmentation, AFittingsBodyTakenForAPipeIsNoPortOfItsOwn) {
  // A valve's run along x, its pipes from 10 cm out; RANSAC also took the union nut on the
  // +x side for a 10 cm pipe, 15 degrees off the run (as on the default mission's Ball-Valve),
  // its axis through the valve's origin. The object joins 2 collinear pipes, not 3.
  const Eigen::Vector3f o(0.2f, 0.1f, 3.0f);
  const float tilt = 15.0f * static_cast<float>(M_PI) / 180.0f;
  const Eigen::Vector3f nut(std::cos(tilt), std::sin(tilt), 0);
  const std::vector<Pipe> pipes = {
      pipeBetween(o + Eigen::Vector3f(-0.6f, 0, 0), o + Eigen::Vector3f(-0.1f, 0, 0)),
      pipeBetween(o + Eigen::Vector3f(0.1f, 0.002f, 0), o + Eigen::Vector3f(0.5f, 0.002f, 0)),
      pipeBetween(o + 0.02f * nut, o + 0.12f * nut)};
  Points points;
  std::vector<std::size_t> remaining;
  addBlock(points, remaining, o);
  const auto objects = recognition::segmentObjects(points, remaining, pipes);
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].pipes, (std::vector<int>{0, 1, 2}));  // all their inliers leave the crop
  EXPECT_EQ(objects[0].ports, 2);
  EXPECT_EQ(objects[0].collinear_pairs, 1);
  EXPECT_EQ(objects[0].group, core::Connectivity::kTwoCollinear);
  // Counting pipes rather than ports, the nut makes it a tee.
  recognition::SegmentationConfig config;
  config.port_angle_rad = 0;
  const auto counted = recognition::segmentObjects(points, remaining, pipes, config);
  ASSERT_EQ(counted.size(), 1u);
  EXPECT_EQ(counted[0].ports, 3);
  EXPECT_EQ(counted[0].group, core::Connectivity::kThreePipes);
}

TEST(Segmentation, APipeCutShortHoldsNoObjectInItsGap) {
  // One pipe along x in two pieces 1 cm apart, a support's block of points under the cut: no
  // object (a collinear object holds its pipes' ends 8 cm apart at least), neither between the
  // pieces nor at their facing ends. The same pieces 12 cm apart: a valve's gap.
  for (const float gap : {0.01f, 0.12f}) {
    const std::vector<Pipe> pipes = {pipeBetween({-0.5f, 0, 3}, {0, 0, 3}),
                                     pipeBetween({gap, 0.002f, 3}, {0.5f, 0.002f, 3})};
    Points points;
    std::vector<std::size_t> remaining;
    addBlock(points, remaining, {0.5f * gap, -0.06f, 3});
    const auto connection = recognition::connected(pipes[0], pipes[1]);
    ASSERT_TRUE(connection.has_value());
    EXPECT_TRUE(connection->collinear);
    EXPECT_EQ(connection->continued, gap < 0.05f);
    const auto objects = recognition::segmentObjects(points, remaining, pipes);
    EXPECT_EQ(objects.size(), gap < 0.05f ? 0u : 1u) << gap;
  }
}

TEST(Segmentation, ObjectAtAFreePipeEndAndNoneAtAnEmptyOne) {
  // A pipe along x ending at x = 0; a socket-sized block of points 6 cm beyond its end.
  const std::vector<Pipe> pipes = {pipeBetween({-0.5f, 0, 3}, {0, 0, 3}),
                                   pipeBetween({0, 0.5f, 3}, {0, 1.0f, 3})};  // ends in nothing
  Points points;
  std::vector<std::size_t> remaining;
  addBlock(points, remaining, {0.06f, 0, 3});
  const auto objects = recognition::segmentObjects(points, remaining, pipes);
  ASSERT_EQ(objects.size(), 1u);
  const auto& c = objects[0];
  EXPECT_FALSE(c.at_intersection);
  EXPECT_EQ(c.pipes, std::vector<int>{0});
  EXPECT_EQ(c.group, core::Connectivity::kOneOrNone);
  // On the pipe's axis, as far out as the points' mean (6 cm).
  EXPECT_LT((c.position - Eigen::Vector3f(0.06f, 0, 3)).norm(), 0.005f) << c.position.transpose();
}

TEST(Segmentation, ASocketGoesToItsObjectAndAPipeOnATiltedAxisStays) {
  // A 30 cm pipe along x ending at x = 0, an object's block 6 cm beyond. Its axis is 1.7
  // degrees off, as Algorithm 1's merge can leave one through a fitting: the points' distance
  // from it ramps by 0.3 mm a centimetre toward the object (on the default mission's scan 0 an
  // Elbow's crop took 8 cm of such a pipe, 1437 of its points, as if it were a socket). With a
  // 3 cm socket (6.5 mm proud) at the end, that socket goes to the object and the pipe stays.
  auto crop = [](bool socket, const recognition::SegmentationConfig& config) {
    std::mt19937 rng(5);
    Points points;
    const Pipe pipe = noisyRevolution(
        points, -0.3f, 0.0f,
        [socket](float x) {
          return 0.032f + 0.03f * (x + 0.15f) + (socket && x > -0.03f ? 0.0065f : 0.0f);
        },
        0.001f, rng);
    std::vector<std::size_t> remaining(points.size());
    std::iota(remaining.begin(), remaining.end(), 0);
    addBlock(points, remaining, {0.06f, 0, 3});
    const auto objects = recognition::segmentObjects(points, remaining, {pipe}, config);
    EXPECT_EQ(objects.size(), 1u);
    // The depths into the pipe of the pipe's points the crop holds.
    std::vector<float> depths;
    if (objects.size() == 1)
      for (std::size_t i : objects[0].crop)
        if (i < pipe.inliers.size()) depths.push_back(-points[i].x());
    return depths;
  };
  EXPECT_TRUE(crop(false, {}).empty());
  const auto with_socket = crop(true, {});
  ASSERT_FALSE(with_socket.empty());
  // The socket's 3 cm, to within a slice, and nothing of the pipe beyond it.
  EXPECT_GT(*std::max_element(with_socket.begin(), with_socket.end()), 0.02f);
  EXPECT_LT(*std::max_element(with_socket.begin(), with_socket.end()), 0.04f);
  // Measured against the median of the whole pipe (socket_reference_m 0, the old rule), the
  // ramp's last centimetres stand proud and are taken.
  recognition::SegmentationConfig median_only;
  median_only.socket_reference_m = 0;
  const auto ramp = crop(false, median_only);
  ASSERT_FALSE(ramp.empty());
  EXPECT_GT(*std::max_element(ramp.begin(), ramp.end()), 0.05f);
}

TEST(ViewCrop, ViewWithPipeStubsIsCutToTheObject) {
  // An R-Tee with 0.4 m stubs at its three ports, seen from 2.75 m: the crop keeps most of the
  // tee and leaves the stubs' points out.
  const sim::ObjectViewRenderer with_stubs(sourceDir() / "models", sim::ViewMode::kIdeal, {}, 1,
                                           0.4);
  const auto view = with_stubs.render(3, Eigen::Vector3d(0.3, -0.5, 0.8).normalized(), 2.75, 0);
  std::set<std::array<float, 3>> pipe_points, object_points;
  for (const auto& q : view.cloud)
    (q.label == core::kLabelPipe ? pipe_points : object_points).insert({q.x, q.y, q.z});
  ASSERT_GT(pipe_points.size(), 1000u);
  ASSERT_GT(object_points.size(), 1000u);
  const auto crop = recognition::cropLikeScan(recognition::cloudPoints(view.cloud),
                                              view.T_sensor_object.translation().cast<float>());
  std::size_t from_pipes = 0, from_object = 0;
  for (const auto& p : crop) {
    from_pipes += pipe_points.count({p.x(), p.y(), p.z()});
    from_object += object_points.count({p.x(), p.y(), p.z()});
  }
  // Measured: 834 of the tee's 1424 points (its sockets' far sides stay with the pipes, as in
  // missions: completeness 0.78 there) and none of the stubs'; the bounds catch a crop that
  // misses the object or keeps a stub.
  EXPECT_GT(from_object, 0.5 * object_points.size())
      << from_object << " of " << object_points.size();
  EXPECT_LT(from_pipes, 0.1 * crop.size()) << from_pipes << " of " << crop.size();
  EXPECT_EQ(from_pipes + from_object, crop.size());
  // The same view without stubs is the object alone.
  const sim::ObjectViewRenderer lone(sourceDir() / "models", sim::ViewMode::kIdeal);
  for (const auto& q : lone.render(3, Eigen::Vector3d(0.3, -0.5, 0.8).normalized(), 2.75, 0).cloud)
    EXPECT_EQ(q.label, 3u);
}

// Clouds no scanner makes, through the whole pipeline: each must end (here, in well under the
// suite's timeout) with no object found, or with core::InputError, never a crash or a hang.
TEST(ScanPipeline, DegenerateCloudsEndWithoutObjects) {
  const recognition::ViewDatabase db = flatDatabase();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> centimetre(-0.005f, 0.005f);
  recognition::Points identical(100000, Eigen::Vector3f(0.1f, -0.2f, 2.0f));
  recognition::Points blob(1000000);
  for (auto& p : blob)
    p = Eigen::Vector3f(centimetre(rng), centimetre(rng), 2.0f + centimetre(rng));
  // A helix 1e30 m across: squared distances overflow a float.
  recognition::Points huge;
  for (int i = 0; i < 20000; ++i) {
    const float a = 0.001f * static_cast<float>(i);
    huge.emplace_back(1e30f * std::cos(a), 1e30f * std::sin(a), 1e30f * 0.1f * a);
  }
  for (const auto* cloud : {&identical, &blob, &huge}) {
    try {
      const auto r = recognition::recognizeScan(*cloud, db);
      EXPECT_TRUE(r.objects.empty()) << r.objects.size() << " objects in " << cloud->size();
      EXPECT_TRUE(r.pipes.pipes.empty()) << r.pipes.pipes.size() << " pipes in " << cloud->size();
    } catch (const core::InputError& e) {
      SUCCEED() << e.what();
    }
  }
}

TEST(Classify, RefusesEmptyNanAndAllZeroQueries) {
  recognition::ViewDatabase db;
  db.config.classes = {{1, "A", "a", {}}};
  recognition::DatabaseView v;
  v.class_id = 1;
  v.descriptors[0] = {recognition::Histogram(308, 1.0f)};
  db.views.push_back(v);
  using recognition::DescriptorType;
  EXPECT_THROW(recognition::classify({}, db, DescriptorType::kCvfh), core::InputError);
  EXPECT_THROW(
      recognition::classify({recognition::Histogram(308, 0.0f)}, db, DescriptorType::kCvfh),
      core::InputError);
  recognition::Histogram nan(308, 1.0f);
  nan[7] = std::nanf("");
  EXPECT_THROW(recognition::classify({nan}, db, DescriptorType::kCvfh), core::InputError);
  EXPECT_EQ(recognition::classify({recognition::Histogram(308, 1.0f)}, db, DescriptorType::kCvfh)
                .class_id,
            1);
}

TEST(Confusion, MeanRecallLeavesOutClassesNeverObserved) {
  // Class 1: 3 of 4 right; class 2 never observed; class 3: 1 of 2 right.
  const std::vector<std::vector<int>> counts = {{3, 1, 0}, {0, 0, 0}, {1, 0, 1}};
  EXPECT_DOUBLE_EQ(recognition::meanRecallPercent(counts), (75.0 + 50.0) / 2);
  EXPECT_DOUBLE_EQ(recognition::meanRecallPercent({{0, 0}, {0, 0}}), 0.0);
}

// The command end to end on a scan of the test structure, against a level-0 database.
class RecognizeCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const auto scene = (sourceDir() / "scenes/test-structure.yaml").string();
    const auto mission = (sourceDir() / "scenes/test-mission.yaml").string();
    ASSERT_EQ(
        runPipescan("mission " + scene + " --trajectory " + mission +
                    " --scans 2 --seed 2 --quiet --out " + (dir_->path() / "mission").string())
            .exit_code,
        0);
    ASSERT_EQ(
        runPipescan("views --level 0 --quiet --out " + (dir_->path() / "db").string()).exit_code,
        0);
  }
  static void TearDownTestSuite() { delete dir_; }
  static TempDir* dir_;
};
TempDir* RecognizeCommand::dir_ = nullptr;

TEST_F(RecognizeCommand, MissionScansOfTheTestStructureFindTheirPipesAndObjects) {
  const fs::path out = dir_->path() / "out";
  const std::string args = "recognize " + (dir_->path() / "mission").string() + " --db " +
                           (dir_->path() / "db").string() + " --png --out ";
  const auto r = runPipescan(args + out.string() + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto scan = nlohmann::json::parse(readText(out / "scan-0000.json"));
  const auto summary = nlohmann::json::parse(readText(out / "evaluation.json"));
  EXPECT_TRUE(fs::is_regular_file(out / "scan-0001.png"));
  EXPECT_EQ(summary.at("scans").get<int>(), 2);
  // The first scans of the default mission see most of the structure from 3 to 4 m: the floor
  // goes, and most pipes and objects are found near their origins (over the whole mission:
  // pipe recall 0.89, object recall 0.94, median error 20 mm; these two scans against this
  // level-0 database: 0.81, 0.96 and 24 mm; the bounds leave a margin for two scans' worth).
  EXPECT_GE(summary.at("plane_points_removed").get<double>(), 0.98);
  EXPECT_LT(summary.at("object_points_lost_to_planes").get<double>(), 0.02);
  EXPECT_GE(summary.at("pipe_recall").get<double>(), 0.6);
  EXPECT_GE(summary.at("object_recall").get<double>(), 0.75);
  EXPECT_LE(summary.at("median_localisation_error_m").get<double>(), 0.04);
  EXPECT_GE(scan.at("objects").size(), 5u);
  for (const auto& o : scan.at("objects"))
    if (!o.contains("not_described")) {
      EXPECT_TRUE(o.at("recognition").contains("cvfh"));
      EXPECT_EQ(o.at("recognition").at("cvfh").at("ranking").size(), 6u);
    }
  // One thread gives the same bytes; a rerun after removing one scan's result (as a kill
  // before its JSON was renamed would leave it) redoes that scan only, to the same bytes.
  const fs::path one = dir_->path() / "out-1";
  ASSERT_EQ(runPipescan(args + one.string() + " --threads 1").exit_code, 0);
  for (const char* f : {"scan-0000.json", "scan-0001.json", "evaluation.json", "evaluation.md"})
    EXPECT_EQ(readText(one / f), readText(out / f)) << f;
  const std::string before = readText(out / "scan-0001.json");
  fs::remove(out / "scan-0001.json");
  const auto again = runPipescan(args + out.string());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("1 from an earlier run"), std::string::npos) << again.out;
  EXPECT_EQ(readText(out / "scan-0001.json"), before);
}

TEST_F(RecognizeCommand, BadInputsExitTwoNamingTheFileAndWriteNothing) {
  const fs::path bad = dir_->path() / "bad";
  fs::create_directories(bad);
  {  // a PCD without x y z
    std::ofstream f(bad / "noxyz.pcd");
    f << "# .PCD v0.7\nVERSION 0.7\nFIELDS intensity\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 1\nHEIGHT 1\n"
         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n0.5\n";
  }
  {  // a valid PCD of no points
    std::ofstream f(bad / "empty.pcd");
    f << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\n"
         "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n";
  }
  core::LabelledCloud nan(3);
  nan[1].x = std::nanf("");
  core::writePcd(nan, bad / "nan.pcd");
  const std::string db = " --db " + (dir_->path() / "db").string();
  for (const char* name : {"noxyz.pcd", "empty.pcd", "nan.pcd"}) {
    const fs::path out = dir_->path() / (std::string("out-") + name);
    const auto r =
        runPipescan("recognize " + (bad / name).string() + db + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / (fs::path(name).stem().string() + ".json"))) << name;
  }
  // Not a database.
  const auto r = runPipescan("recognize " + (dir_->path() / "mission").string() + " --db " +
                             bad.string() + " --out " + (dir_->path() / "out-nodb").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_->path() / "out-nodb"));
}

}  // namespace
}  // namespace pipescan::test
