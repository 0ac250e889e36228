#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>

#include "pipescan/core/PeakMemory.hpp"

namespace pipescan::test {
namespace {

// 200 MB touched raise the peak by about that much (the pages are resident once written);
// freed and reset, the peak falls back below it, so a stage after a large one reports its own.
TEST(PeakMemory, FollowsALargeBlockAndResetsAfterIt) {
  const double before = core::peakMemoryMb();
  ASSERT_TRUE(std::isfinite(before));
  ASSERT_GT(before, 0.0);
  constexpr std::size_t kBytes = 200'000'000;
  {
    std::unique_ptr<char[]> block(new char[kBytes]);
    std::memset(block.get(), 1, kBytes);
    const double with = core::peakMemoryMb();
    // Other threads may have freed memory meanwhile; the block itself is 200 MB.
    EXPECT_GE(with, before + 190.0) << "before " << before << " MB, with the block " << with;
    EXPECT_EQ(block[kBytes / 2], 1);
  }
  if (!core::resetPeakMemory()) GTEST_SKIP() << "the kernel refuses /proc/self/clear_refs";
  const double after = core::peakMemoryMb();
  EXPECT_LT(after, before + 100.0) << "before " << before << " MB, after the reset " << after;
}

}  // namespace
}  // namespace pipescan::test
