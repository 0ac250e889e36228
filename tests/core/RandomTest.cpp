#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pipescan/core/Random.hpp"

namespace pipescan::test {
namespace {

TEST(Rng, SameSeedAndStreamGiveSameSequence) {
  core::Rng a(42, 7), b(42, 7);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next(), b.next());
}

TEST(Rng, StreamsAndSeedsDiffer) {
  core::Rng a(42, 0), b(42, 1), c(43, 0);
  int same_ab = 0, same_ac = 0;
  for (int i = 0; i < 1000; ++i) {
    const auto x = a.next();
    same_ab += x == b.next();
    same_ac += x == c.next();
  }
  EXPECT_EQ(same_ab, 0);
  EXPECT_EQ(same_ac, 0);
}

TEST(Rng, GoldenValuesNeverChange) {
  // Data files (scans, databases) depend on these exact numbers: a change of algorithm or
  // seeding breaks every user's reproducibility and must be deliberate.
  core::Rng r(1, 0);
  EXPECT_EQ(r.next(), 17154914556750032435ULL);
  EXPECT_EQ(r.next(), 15481925071032317162ULL);
  // (The normal changed once, deliberately, from Marsaglia's polar method to Box-Muller.)
  core::Rng q(2024, 3);
  EXPECT_EQ(q.normal(), 0.17734848254121183);
}

TEST(Rng, NormalPairsAreBoxMullerOfTwoUniforms) {
  // Against the C library's logarithm, cosine and sine on the same uniforms. Both sides are
  // within a few ulp of the exact pair: the angle 2 pi u2 carries up to 7e-16 of rounding and
  // the radius is at most 8.6, so 1e-14 bounds the difference; a wrong quarter turn, sign or
  // series coefficient gives differences of 1e-6 and more.
  core::Rng rng(31, 2), twin(31, 2);
  constexpr double kTwoPi = 6.283185307179586;
  double worst = 0, largest = 0;
  for (int i = 0; i < 100000; ++i) {
    const double z0 = rng.normal(), z1 = rng.normal();
    const double u1 = twin.uniform(), u2 = twin.uniform();
    const double radius = std::sqrt(-2.0 * std::log(1.0 - u1));
    worst = std::max({worst, std::abs(z0 - radius * std::cos(kTwoPi * u2)),
                      std::abs(z1 - radius * std::sin(kTwoPi * u2))});
    largest = std::max(largest, radius);
  }
  EXPECT_LT(worst, 1e-14);
  EXPECT_GT(largest, 4.0);             // the tail was reached
  ASSERT_EQ(rng.next(), twin.next());  // two uniforms a pair, none rejected
}

TEST(Rng, NormalsInBulkAreTheDrawsOneByOne) {
  // Odd and even counts, blocks' edges (64 pairs), and a spare carried across calls both ways.
  core::Rng bulk(77, 5), single(77, 5);
  std::vector<double> out;
  for (const std::size_t n : {1, 2, 3, 0, 127, 128, 129, 300, 1, 1, 5}) {
    out.assign(n, 0.0);
    bulk.normals(out.data(), n);
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(out[i], single.normal()) << n << " " << i;
    ASSERT_EQ(bulk.normal(), single.normal());
  }
  ASSERT_EQ(bulk.next(), single.next());
}

TEST(Rng, NormalHasUnitMomentsAndUniformIsInRange) {
  // n = 200000: the standard error of the mean is 0.0022 and of the variance 0.0032, so
  // 0.01 bounds are about 4.5 sigma (no flaky failures) yet catch a wrong scale or offset.
  core::Rng r(123, 4);
  const int n = 200000;
  double sum = 0, sum2 = 0, usum = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    sum += x;
    sum2 += x * x;
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    usum += u;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.015);
  EXPECT_NEAR(usum / n, 0.5, 0.003);
}

TEST(Rng, BelowIsUniformOverSmallRange) {
  core::Rng r(9, 9);
  int counts[5] = {};
  for (int i = 0; i < 50000; ++i) ++counts[r.below(5)];
  // Expected 10000 each, sigma about 89: 500 is over 5 sigma.
  for (int c : counts) EXPECT_NEAR(c, 10000, 500);
}

}  // namespace
}  // namespace pipescan::test
