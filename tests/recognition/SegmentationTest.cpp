// The semantic segmentation (§2.4, Algorithm 2) and view crops on synthetic pipes and blocks.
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

}  // namespace
}  // namespace pipescan::test
