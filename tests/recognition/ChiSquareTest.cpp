#include <gtest/gtest.h>

#include "pipescan/core/Random.hpp"
#include "pipescan/recognition/database/ChiSquare.hpp"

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

}  // namespace
}  // namespace pipescan::test
