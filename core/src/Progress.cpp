#include "pipescan/core/Progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace pipescan::core {

Progress& Progress::silent() {
  static Progress none("", 0, false);
  return none;
}

Progress::Progress(std::string label, std::size_t total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() {
  finish();
}

void Progress::reset(std::string label, std::size_t total) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (enabled_ && drawn_) std::fputc('\n', stderr);
  label_ = std::move(label);
  total_ = total;
  done_ = 0;
  drawn_ = false;
  start_ = std::chrono::steady_clock::now();
}

void Progress::advance(std::size_t n) {
  done_ += n;
  if (enabled_) draw(false);
}

void Progress::finish() {
  if (!enabled_) return;
  draw(true);
  std::lock_guard<std::mutex> lock(mutex_);
  if (drawn_) std::fputc('\n', stderr);
  drawn_ = false;
}

void Progress::draw(bool force) {
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;  // another thread is drawing; its line is fresh enough
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const std::size_t done = done_.load();
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  if (total_ > 0) {
    std::fprintf(stderr, "\r%s: %zu/%zu (%3.0f%%) %.1f s\x1b[K", label_.c_str(), done, total_,
                 100.0 * static_cast<double>(done) / static_cast<double>(total_), elapsed_s);
  } else {
    std::fprintf(stderr, "\r%s: %zu %.1f s\x1b[K", label_.c_str(), done, elapsed_s);
  }
  std::fflush(stderr);
  drawn_ = true;
}

bool stderrIsTerminal() {
  return ::isatty(STDERR_FILENO) == 1;
}

}  // namespace pipescan::core
