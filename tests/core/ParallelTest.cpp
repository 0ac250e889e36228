#include <gtest/gtest.h>

#include <atomic>
#include <vector>

#include "pipescan/core/Parallel.hpp"

namespace pipescan::core {
namespace {

// Every item in exactly one range, ranges of `block` items starting at multiples of it, the
// last one shorter; nothing for n = 0.
TEST(ParallelForRanges, CoversEveryItemOnceInBlockAlignedRanges) {
  for (const std::size_t n : {0u, 1u, 4095u, 4096u, 4097u, 10000u}) {
    for (const int threads : {1, 2}) {
      ThreadLimit limit(threads);
      std::vector<std::atomic<int>> seen(n);
      std::atomic<std::size_t> ranges{0};
      std::atomic<bool> misaligned{false};
      parallelForRanges(n, 4096, [&](std::size_t begin, std::size_t end) {
        if (begin % 4096 != 0 || end <= begin || (end - begin != 4096 && end != n))
          misaligned = true;
        for (std::size_t i = begin; i < end; ++i) ++seen[i];
        ++ranges;
      });
      EXPECT_FALSE(misaligned) << "n " << n;
      EXPECT_EQ(ranges, (n + 4095) / 4096) << "n " << n;
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(seen[i], 1) << "item " << i << " of " << n;
    }
  }
}

}  // namespace
}  // namespace pipescan::core
