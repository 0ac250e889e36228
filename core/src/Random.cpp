#include "pipescan/core/Random.hpp"

#include <algorithm>
#include <cmath>

#include "pipescan/core/Error.hpp"

namespace pipescan::core {
namespace {

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t rotl(std::uint64_t x, int k) {
  return (x << k) | (x >> (64 - k));
}

// The polar method's next accepted point (u, v) in the unit disc, s = u^2 + v^2.
inline void polarPoint(Rng& rng, double& u, double& v, double& s) {
  do {
    u = 2.0 * rng.uniform() - 1.0;
    v = 2.0 * rng.uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
}

// The factor that turns an accepted polar point into two normals, given log(s) (which
// normals() takes for many points before the rest, so that the rest vectorises).
double polarFactor(double s, double log_s) {
  return std::sqrt(-2.0 * log_s / s);
}

}  // namespace

Rng::Rng(std::uint64_t seed, std::uint64_t stream) {
  // Mixing the stream through splitmix first keeps neighbouring streams uncorrelated.
  std::uint64_t x = seed;
  std::uint64_t mixed = splitmix64(x) ^ (stream * 0xd1b54a32d192ed03ULL);
  for (auto& s : s_) s = splitmix64(mixed);
}

std::uint64_t Rng::next() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() {
  return static_cast<double>(next() >> 11) * 0x1.0p-53;
}

double Rng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u, v, s;
  polarPoint(*this, u, v, s);
  const double f = polarFactor(s, std::log(s));
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

void Rng::normals(double* out, std::size_t n) {
  std::size_t i = 0;
  if (n > 0 && has_spare_) {
    out[i++] = spare_;
    has_spare_ = false;
  }
  // Blocks of pairs: the accepted points of each (drawn in normal()'s order), their logs, then
  // the factors of the whole block in one vectorised loop.
  constexpr std::size_t kBlock = 64;
  double u[kBlock], v[kBlock], s[kBlock], f[kBlock];
  while (i < n) {
    const std::size_t pairs = std::min(kBlock, (n - i + 1) / 2);
    for (std::size_t k = 0; k < pairs; ++k) polarPoint(*this, u[k], v[k], s[k]);
    for (std::size_t k = 0; k < pairs; ++k) f[k] = std::log(s[k]);
    for (std::size_t k = 0; k < pairs; ++k) f[k] = polarFactor(s[k], f[k]);
    for (std::size_t k = 0; k < pairs; ++k) {
      out[i++] = u[k] * f[k];
      if (i < n) {
        out[i++] = v[k] * f[k];
      } else {
        spare_ = v[k] * f[k];
        has_spare_ = true;
      }
    }
  }
}

std::uint64_t Rng::below(std::uint64_t n) {
  PIPESCAN_CHECK_GT(n, 0u);
  // Rejection removes the modulo bias.
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  std::uint64_t x;
  do x = next();
  while (x >= limit);
  return x % n;
}

}  // namespace pipescan::core
