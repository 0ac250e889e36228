// The scan pipeline end to end on degenerate clouds, the classifier's refusals and the
// confusion matrix's mean recall.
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

}  // namespace
}  // namespace pipescan::test
