// The one random-number generator (core/random.hpp): the SplitMix64 reference vector, the
// counter and stream properties, and the distributions against their closed-form moments.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <random>
#include <vector>

#include "core/hash.hpp"
#include "core/random.hpp"

using hcsl::Rng;

static_assert(std::uniform_random_bit_generator<Rng>);

TEST_CASE("random: Rng is SplitMix64 (the reference vector for seed 1234567)") {
  // Vigna's splitmix64.c, seed 1234567: the first five outputs.
  const std::array<std::uint64_t, 5> expected = {6457827717110365317ull, 3203168211198807973ull,
                                                 9817491932198370423ull, 4593380528125082431ull,
                                                 16408922859458223821ull};
  Rng rng(1234567);
  for (std::uint64_t want : expected) CHECK(rng() == want);
  // The uniform double is the top 53 bits: the first draw of the vector, scaled.
  Rng again(1234567);
  CHECK(again.uniform() == static_cast<double>(expected[0] >> 11) * 0x1.0p-53);
}

TEST_CASE("random: the stream is a counter: discard(n) equals n draws") {
  Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) a();
  b.discard(1000);
  for (int i = 0; i < 10; ++i) CHECK(a() == b());
}

TEST_CASE("random: the stream (seed, a, b, c) starts at mix_seed(seed, a, b, c)") {
  Rng stream(7, 3, 11, 5);
  Rng raw(hcsl::mix_seed(7, 3, 11, 5));
  for (int i = 0; i < 10; ++i) CHECK(stream() == raw());
  // Neighbouring stream ids give unrelated first draws.
  CHECK(Rng(7, 3, 11)() != Rng(7, 3, 12)());
  CHECK(Rng(7, 3)() != Rng(8, 3)());
}

TEST_CASE("random: uniform and normal have their closed-form moments (within 5 sigma)") {
  Rng rng(2024);
  const int n = 200000;
  double sum = 0.0, sum2 = 0.0, nsum = 0.0, nsum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    sum += u;
    sum2 += u * u;
    const double z = rng.normal();
    REQUIRE(std::isfinite(z));
    nsum += z;
    nsum2 += z * z;
  }
  // U(0, 1): mean 1/2 (sd of the mean sqrt(1/12 / n)), E[u^2] = 1/3 (sd sqrt(4/45 / n)).
  CHECK(std::fabs(sum / n - 0.5) < 5.0 * std::sqrt(1.0 / 12.0 / n));
  CHECK(std::fabs(sum2 / n - 1.0 / 3.0) < 5.0 * std::sqrt(4.0 / 45.0 / n));
  // N(0, 1): mean 0 (sd 1/sqrt(n)), E[z^2] = 1 (sd sqrt(2 / n)).
  CHECK(std::fabs(nsum / n) < 5.0 / std::sqrt(n));
  CHECK(std::fabs(nsum2 / n - 1.0) < 5.0 * std::sqrt(2.0 / n));
  // normal(mean, sigma) is the affine map of the same draw.
  Rng a(5), b(5);
  CHECK(a.normal(3.0, 2.0) == 3.0 + 2.0 * b.normal());
}

TEST_CASE("random: below(bound) is uniform (chi-square) and permutation permutes") {
  Rng rng(99);
  const int bound = 7, n = 70000;
  std::array<int, bound> counts{};
  for (int i = 0; i < n; ++i) {
    const std::uint64_t k = rng.below(bound);
    REQUIRE(k < bound);
    ++counts[k];
  }
  double chi2 = 0.0;
  const double expected = static_cast<double>(n) / bound;
  for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
  CHECK(chi2 < 22.46);  // chi-square, 6 degrees of freedom: P(> 22.46) = 0.001
  std::vector<std::int64_t> p = rng.permutation(100);
  std::vector<std::int64_t> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  for (std::int64_t i = 0; i < 100; ++i) CHECK(sorted[static_cast<std::size_t>(i)] == i);
  CHECK(p != sorted);
  CHECK(Rng(1).permutation(50) == Rng(1).permutation(50));
}

TEST_CASE("random: Rng drives the standard library's distributions") {
  Rng rng(3);
  std::uniform_int_distribution<int> dice(1, 6);
  std::poisson_distribution<int> poisson(4.0);
  double sum = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const int d = dice(rng);
    REQUIRE(d >= 1);
    REQUIRE(d <= 6);
    sum += poisson(rng);
  }
  CHECK(std::fabs(sum / n - 4.0) < 5.0 * std::sqrt(4.0 / n));  // Poisson: mean = variance
}
