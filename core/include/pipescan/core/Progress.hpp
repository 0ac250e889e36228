#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace pipescan::core {

/// Progress of a long job, shown as one self-overwriting line on stderr. Libraries take a
/// `Progress&` and call `advance()` from any thread; whether anything is shown is the caller's
/// choice (the tools show it only when stderr is a terminal and --quiet is not given).
class Progress {
 public:
  /// A reporter that shows nothing: the default for library calls.
  static Progress& silent();

  Progress(std::string label, std::size_t total, bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Starts a new phase with its own label and total (the line is redrawn).
  void reset(std::string label, std::size_t total);
  /// Counts `n` more units done; thread-safe, redraws at most ten times a second.
  void advance(std::size_t n = 1);
  /// Ends the line; called by the destructor too.
  void finish();

  std::size_t done() const { return done_.load(); }
  bool enabled() const { return enabled_; }

 private:
  void draw(bool force);

  std::string label_;
  std::size_t total_;
  bool enabled_;
  bool drawn_ = false;
  std::atomic<std::size_t> done_{0};
  std::mutex mutex_;
  std::chrono::steady_clock::time_point last_draw_{};
  std::chrono::steady_clock::time_point start_;
};

/// True when stderr is a terminal, i.e. progress lines would be seen by a person.
bool stderrIsTerminal();

}  // namespace pipescan::core
