#include "pipescan/core/Parallel.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <thread>

#include "pipescan/core/Error.hpp"

namespace pipescan::core {

struct ThreadLimit::Impl {
  std::unique_ptr<tbb::global_control> control;
};

ThreadLimit::ThreadLimit(int threads) : impl_(std::make_unique<Impl>()) {
  PIPESCAN_CHECK_GE(threads, 0);
  if (threads > 0)
    impl_->control = std::make_unique<tbb::global_control>(
        tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
}

ThreadLimit::~ThreadLimit() = default;

void parallelFor(std::size_t n, const std::function<void(std::size_t)>& body) {
  // Each loop gets an isolated context: when a task of an outer loop throws (a full disk), TBB
  // cancels that loop, and a loop nested in a sibling task would otherwise be cancelled with it
  // and return early with part of its work silently undone (a view rendered with no points was
  // then recorded as skipped). Isolated, a nested loop finishes or throws itself.
  tbb::task_group_context context(tbb::task_group_context::isolated);
  tbb::parallel_for(
      std::size_t{0}, n, [&](std::size_t i) { body(i); }, context);
}

void parallelForRanges(std::size_t n, std::size_t block,
                       const std::function<void(std::size_t, std::size_t)>& body) {
  PIPESCAN_CHECK_GT(block, std::size_t{0});
  parallelFor((n + block - 1) / block, [&](std::size_t k) {
    const std::size_t begin = k * block;
    body(begin, std::min(n, begin + block));
  });
}

int hardwareThreads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

}  // namespace pipescan::core
