#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "pipescan/core/Random.hpp"
#include "pipescan/recognition/database/ChiSquare.hpp"
#include "pipescan/recognition/database/Classifier.hpp"

namespace pipescan::test {
namespace {

std::vector<float> randomHistogram(core::Rng& rng, std::size_t bins) {
  std::vector<float> h(bins);
  for (auto& v : h) v = rng.uniform() < 0.3 ? 0.0f : static_cast<float>(rng.uniform(0, 10));
  return h;
}

TEST(ChiSquare, ZeroOnIdenticalAndSymmetric) {
  core::Rng rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const auto a = randomHistogram(rng, 308), b = randomHistogram(rng, 308);
    EXPECT_EQ(recognition::chiSquare(a, a), 0.0);
    EXPECT_DOUBLE_EQ(recognition::chiSquare(a, b), recognition::chiSquare(b, a));
    EXPECT_GT(recognition::chiSquare(a, b), 0.0);
  }
}

TEST(ChiSquare, HandComputedValueAndEmptyBinsSkipped) {
  // (1-3)^2/4 + (2-0)^2/2 + skipped 0/0 bin + (0-5)^2/5 = 1 + 2 + 5 = 8
  const std::vector<float> a{1, 2, 0, 0}, b{3, 0, 0, 5};
  EXPECT_DOUBLE_EQ(recognition::chiSquare(a, b), 8.0);
}

TEST(ChiSquare, ViewDistanceIsMinimumOverPairs) {
  const std::vector<std::vector<float>> a{{1, 0}, {0, 1}}, b{{5, 5}, {0, 1}};
  EXPECT_DOUBLE_EQ(recognition::viewDistance(a, b), 0.0);
  const std::vector<std::vector<float>> c{{2, 0}};
  // min(chi2({1,0},{2,0}) = 1/3, chi2({0,1},{2,0}) = 2 + 1 = 3)
  EXPECT_DOUBLE_EQ(recognition::viewDistance(a, c), 1.0 / 3.0);
}

// The bounded sum is the full sum, bit for bit, wherever it is within the bound, and infinity
// only where the full sum exceeds it.
TEST(ChiSquare, WithinABoundIsTheFullSumOrInfinity) {
  core::Rng rng(9);
  for (int trial = 0; trial < 500; ++trial) {
    const std::size_t bins = 1 + static_cast<std::size_t>(rng.uniform(0, 700));
    const auto a = randomHistogram(rng, bins), b = randomHistogram(rng, bins);
    const double full = recognition::chiSquare(a, b);
    const double bound = full * rng.uniform(0.5, 1.5);
    const double within = recognition::chiSquareWithin(a.data(), b.data(), bins, bound);
    if (full <= bound)
      EXPECT_EQ(within, full) << "bins " << bins << " bound " << bound;
    else
      EXPECT_EQ(within, std::numeric_limits<double>::infinity()) << full << " > " << bound;
    EXPECT_EQ(recognition::chiSquareWithin(a.data(), b.data(), bins, full), full);  // at the bound
  }
}

// classify() stops sums that cannot decide; its answer is the one of every full sum (the
// reference below: each view's viewDistance, sorted, the k nearest voting), field by field.
TEST(ChiSquare, ClassifyGivesTheAnswerOfEveryFullSum) {
  core::Rng rng(21);
  recognition::ViewDatabase db;
  db.config.classes = {{1, "A", "a", {}}, {2, "B", "b", {}}, {3, "C", "c", {}}};
  const auto type = recognition::DescriptorType::kCvfh;
  const std::size_t bins = recognition::descriptorBins(type);
  for (int v = 0; v < 120; ++v) {
    recognition::DatabaseView view;
    view.class_id = 1 + v % 3;
    auto& d = view.descriptors[static_cast<std::size_t>(type)];
    for (int h = 0, n = 1 + v % 4; h < n; ++h) d.push_back(randomHistogram(rng, bins));
    if (v == 77) d = db.views[12].of(type);  // a tie between two views
    db.views.push_back(view);
  }
  for (int k : {1, 3, 7}) {
    for (int trial = 0; trial < 40; ++trial) {
      recognition::Descriptors query;
      for (int h = 0, n = 1 + trial % 3; h < n; ++h) query.push_back(randomHistogram(rng, bins));
      if (trial == 5) query = db.views[12].of(type);  // distance 0 to two views at once
      std::vector<std::pair<double, std::size_t>> all;
      for (std::size_t i = 0; i < db.views.size(); ++i)
        all.push_back({recognition::viewDistance(query, db.views[i].of(type)), i});
      std::sort(all.begin(), all.end());
      std::map<int, std::pair<double, int>> reference;  // class: nearest, votes
      for (const auto& c : db.config.classes)
        reference[c.id] = {std::numeric_limits<double>::infinity(), 0};
      for (std::size_t r = 0; r < all.size(); ++r) {
        auto& s = reference[db.views[all[r].second].class_id];
        s.first = std::min(s.first, all[r].first);
        if (r < static_cast<std::size_t>(k)) ++s.second;
      }
      const auto got = recognition::classify(query, db, type, {k});
      EXPECT_EQ(got.distance, all.front().first) << "k " << k << " trial " << trial;
      EXPECT_EQ(got.view, all.front().second) << "k " << k << " trial " << trial;
      ASSERT_EQ(got.ranking.size(), 3u);
      for (const auto& s : got.ranking) {
        EXPECT_EQ(s.distance, reference[s.class_id].first) << "class " << s.class_id;
        EXPECT_EQ(s.votes, reference[s.class_id].second) << "class " << s.class_id;
      }
    }
  }
}

}  // namespace
}  // namespace pipescan::test
