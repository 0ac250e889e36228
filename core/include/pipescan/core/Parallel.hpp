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

/// Number of hardware threads.
int hardwareThreads();

}  // namespace pipescan::core
