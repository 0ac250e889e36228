#include "pipescan/core/Random.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/VectorClones.hpp"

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

// Standard normals by the Box-Muller transform from two uniforms, in elementwise IEEE
// operations and integer bit work only (the logarithm, sine and cosine below), so that a loop
// over pairs vectorises and every processor and C library gives the same bits. No draw is
// rejected: each pair of normals takes exactly two uniforms.

// ln x for normal x > 0: x = 2^e m with m in [sqrt(1/2), sqrt(2)), ln m = 2 atanh(f) with
// f = (m - 1) / (m + 1), |f| <= 0.172, by its series to f^21 (truncation below 1e-18), and
// e ln 2 in two parts (Cody and Waite's, as in fdlibm).
inline double logLane(double x) {
  constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kSqrt2 = 1.4142135623730951;
  constexpr std::uint64_t kMantissa = (std::uint64_t{1} << 52) - 1;
  constexpr std::uint64_t kOne = std::uint64_t{1023} << 52;
  constexpr std::uint64_t kTwo52 = 0x4330000000000000ULL;  // the bits of 2^52
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  // The biased exponent as a double, exactly: its integer put into 2^52's mantissa.
  const std::uint64_t exponent_bits = (bits >> 52) | kTwo52;
  double e;
  std::memcpy(&e, &exponent_bits, sizeof e);
  e -= 4503599627370496.0 + 1023.0;
  const std::uint64_t mantissa_bits = (bits & kMantissa) | kOne;
  double m;
  std::memcpy(&m, &mantissa_bits, sizeof m);  // in [1, 2)
  const bool high = m > kSqrt2;
  m = high ? 0.5 * m : m;
  e = high ? e + 1.0 : e;
  const double f = (m - 1.0) / (m + 1.0), f2 = f * f;
  constexpr double c[] = {1.0 / 21, 1.0 / 19, 1.0 / 17, 1.0 / 15, 1.0 / 13, 1.0 / 11,
                          1.0 / 9,  1.0 / 7,  1.0 / 5,  1.0 / 3,  1.0};
  double p = c[0];
  for (int i = 1; i < 11; ++i) p = p * f2 + c[i];
  return e * kLn2Hi + (e * kLn2Lo + 2.0 * f * p);
}

// cos(2 pi u) and sin(2 pi u) for u in [0, 1) a multiple of 2^-53: u = q / 4 + r exactly with
// |r| <= 1/8, so x = 2 pi r is within pi/4, where the Taylor series to x^17 (sine) and x^16
// (cosine) are below 1e-17 off; the quarter turns q swap and negate them.
inline void turnLane(double u, double& cos_out, double& sin_out) {
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  constexpr double kTwoPi = 6.283185307179586;
  const double shifted = 4.0 * u + kShift;
  const double q = shifted - kShift;
  std::uint64_t q_bits;
  std::memcpy(&q_bits, &shifted, sizeof q_bits);
  const std::uint64_t quarter = q_bits & 3u;
  const double x = (u - 0.25 * q) * kTwoPi, x2 = x * x;
  constexpr double sc[] = {1.0 / 355687428096000.0,
                           -1.0 / 1307674368000.0,
                           1.0 / 6227020800.0,
                           -1.0 / 39916800.0,
                           1.0 / 362880.0,
                           -1.0 / 5040.0,
                           1.0 / 120.0,
                           -1.0 / 6.0,
                           1.0};
  constexpr double cc[] = {1.0 / 20922789888000.0,
                           -1.0 / 87178291200.0,
                           1.0 / 479001600.0,
                           -1.0 / 3628800.0,
                           1.0 / 40320.0,
                           -1.0 / 720.0,
                           1.0 / 24.0,
                           -0.5,
                           1.0};
  double s = sc[0], c = cc[0];
  for (int i = 1; i < 9; ++i) {
    s = s * x2 + sc[i];
    c = c * x2 + cc[i];
  }
  s *= x;
  const bool odd = (quarter & 1u) != 0;
  const double cos_r = odd ? s : c, sin_r = odd ? c : s;
  cos_out = (quarter == 1u) | (quarter == 2u) ? -cos_r : cos_r;
  sin_out = quarter >= 2u ? -sin_r : sin_r;
}

// The pair of normals of two uniforms u1, u2 in [0, 1): radius sqrt(-2 ln(1 - u1)) (1 - u1 is
// exact and in (0, 1]), angle 2 pi u2.
inline void boxMuller(double u1, double u2, double& z0, double& z1) {
  const double radius = std::sqrt(-2.0 * logLane(1.0 - u1));
  double c, s;
  turnLane(u2, c, s);
  z0 = radius * c;
  z1 = radius * s;
}

PIPESCAN_VECTOR_CLONES
void boxMullerLanes(const double* __restrict u1, const double* __restrict u2, std::size_t n,
                    double* __restrict z0, double* __restrict z1) {
  for (std::size_t i = 0; i < n; ++i) boxMuller(u1[i], u2[i], z0[i], z1[i]);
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

std::uint64_t Rng::poisson(double mean) {
  PIPESCAN_CHECK_GE(mean, 0.0);
  PIPESCAN_CHECK(std::isfinite(mean));
  constexpr double kExactUpTo = 64.0;
  if (mean > kExactUpTo) {
    const double k = std::floor(mean + std::sqrt(mean) * normal() + 0.5);
    return k > 0.0 ? static_cast<std::uint64_t>(k) : 0;
  }
  // Events of a unit-rate process until time `mean`: gaps -ln(1 - u).
  std::uint64_t count = 0;
  for (double time = -logLane(1.0 - uniform()); time <= mean; time -= logLane(1.0 - uniform()))
    ++count;
  return count;
}

double Rng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = uniform(), u2 = uniform();
  double z0;
  boxMuller(u1, u2, z0, spare_);
  has_spare_ = true;
  return z0;
}

void Rng::normals(double* out, std::size_t n) {
  std::size_t i = 0;
  if (n > 0 && has_spare_) {
    out[i++] = spare_;
    has_spare_ = false;
  }
  // Blocks of pairs: their uniforms (drawn in normal()'s order), then the whole block's
  // transforms in one vectorised loop.
  constexpr std::size_t kBlock = 64;
  double u1[kBlock], u2[kBlock], z0[kBlock], z1[kBlock];
  while (i < n) {
    const std::size_t pairs = std::min(kBlock, (n - i + 1) / 2);
    for (std::size_t k = 0; k < pairs; ++k) {
      u1[k] = uniform();
      u2[k] = uniform();
    }
    boxMullerLanes(u1, u2, pairs, z0, z1);
    for (std::size_t k = 0; k < pairs; ++k) {
      out[i++] = z0[k];
      if (i < n) {
        out[i++] = z1[k];
      } else {
        spare_ = z1[k];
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
