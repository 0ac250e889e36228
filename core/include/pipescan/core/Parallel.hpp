#pragma once

#include <cstddef>
#include <functional>
#include <memory>

namespace pipescan::core {

/// Caps the worker threads of every parallel loop while it lives (`threads == 0`: all cores).
/// Results never depend on the cap: parallel work is split by item, each with its own stream.
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Runs body(i) for i in [0, n) on the thread pool; body must not depend on the order.
void parallelFor(std::size_t n, const std::function<void(std::size_t)>& body);

/// Runs body(begin, end) over [0, n) cut into consecutive ranges of `block` items (the last
/// one shorter), on the thread pool: for loops whose items are too small to be tasks of their
/// own. Range k starts at k * block, so a body can keep per-range results by begin / block.
void parallelForRanges(std::size_t n, std::size_t block,
                       const std::function<void(std::size_t begin, std::size_t end)>& body);

/// Number of hardware threads.
int hardwareThreads();

}  // namespace pipescan::core
