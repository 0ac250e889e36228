#pragma once

#include <cstddef>
#include <cstdint>

namespace pipescan::core {

/// A small, fast random stream with a fixed algorithm (xoshiro256**, seeded by splitmix64), so
/// that results are the same bytes on every platform and standard library. Reproducibility at
/// any thread count comes from giving each unit of work (a scan line, a view) its own stream:
/// `Rng(seed, stream)` depends only on the two numbers, never on which thread draws it.
class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream = 0);

  std::uint64_t next();
  /// Uniform in [0, 1), 53 random bits.
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box-Muller from two uniforms, in plain IEEE operations: the same bits
  /// with every C library and processor; the pair's second value is kept for the next call).
  double normal();
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  /// n standard normals: the same values, and the same state after, as n calls of normal()
  /// (the transforms of many pairs at once, vectorised).
  void normals(double* out, std::size_t n);
  /// Uniform integer in [0, n); n > 0.
  std::uint64_t below(std::uint64_t n);
  /// Poisson count of the given mean (>= 0): exact (exponential gaps in unit time, in the
  /// same IEEE logarithm as normal()) up to a mean of 64, the normal approximation rounded
  /// above (its distribution is within 2 % of Poisson's there).
  std::uint64_t poisson(double mean);

 private:
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace pipescan::core
