// The one random-number generator of hcsl: SplitMix64 (Steele, Lea and Flood 2014), a
// counter-based stream. Draw n (from 0) of the stream that starts at state s is
//   x_n = splitmix64(s + n * gamma)  (mod 2^64),  gamma = 0x9e3779b97f4a7c15 (2^64 / golden ratio),
// splitmix64 being the SplitMix64 step of core/hash.hpp. Streams are derived from
// (seed, stream ids) with mix_seed (core/hash.hpp), so every frame, row, sample or image draws
// from its own stream and results never depend on the thread count or the order of work.
//
// Rng is a UniformRandomBitGenerator (64-bit), so it drives <random> distributions; those are
// implementation-defined, though, so wherever a result must be the same with every standard
// library, use the members below (uniform, below, normal, shuffle, permutation), which are
// defined here bit for bit.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <utility>
#include <vector>

#include "core/hash.hpp"

namespace hcsl {

class Rng {
 public:
  using result_type = std::uint64_t;
  static constexpr std::uint64_t kGamma = 0x9e3779b97f4a7c15ull;

  // The stream whose state starts at `seed` (seed 0 is as good as any other).
  explicit Rng(std::uint64_t seed) : m_state(seed) {}
  // The stream of (seed, a, b, c): starts at mix_seed(seed, a, b, c).
  Rng(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0)
      : m_state(mix_seed(seed, a, b, c)) {}

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<result_type>::max(); }
  // The next 64 random bits.
  result_type operator()() {
    const std::uint64_t out = splitmix64(m_state);
    m_state += kGamma;
    return out;
  }
  std::uint64_t next() { return (*this)(); }
  // Skips n draws in O(1) (the stream is a counter).
  void discard(std::uint64_t n) { m_state += n * kGamma; }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, bound), bound >= 1, without modulo bias (the top partial range of
  // 2^64 is rejected and drawn again).
  std::uint64_t below(std::uint64_t bound) {
    const std::uint64_t limit = max() - max() % bound;
    for (;;) {
      const std::uint64_t x = next();
      if (x < limit) return x % bound;
    }
  }
  // Standard normal by Box-Muller; both values of a pair are used (the second is kept for the
  // next call), the first uniform drawn from (0, 1] so the logarithm is finite.
  double normal() {
    if (m_has_spare) {
      m_has_spare = false;
      return m_spare;
    }
    const double u1 = 1.0 - uniform();
    const double u2 = uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    m_spare = radius * std::sin(2.0 * std::numbers::pi * u2);
    m_has_spare = true;
    return radius * std::cos(2.0 * std::numbers::pi * u2);
  }
  // Normal with the given mean and standard deviation.
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  // Fisher-Yates shuffle (from the back, swapping element i-1 with a uniform one of 0..i-1).
  template <typename T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[below(i)]);
  }
  // A uniformly random permutation of 0..n-1.
  std::vector<std::int64_t> permutation(std::int64_t n) {
    std::vector<std::int64_t> p(static_cast<std::size_t>(n));
    std::iota(p.begin(), p.end(), std::int64_t{0});
    shuffle(p);
    return p;
  }

 private:
  std::uint64_t m_state;
  double m_spare = 0.0;
  bool m_has_spare = false;
};

}  // namespace hcsl
