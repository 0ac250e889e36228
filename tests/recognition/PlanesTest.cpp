// Plane detection (§2.2) on a synthetic floor with a pipe above it.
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

}  // namespace
}  // namespace pipescan::test
