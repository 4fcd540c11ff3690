// FNV-1a 64-bit hash, used for provenance (which scene file produced a capture), and the
// SplitMix64 mixing that derives independent random streams from a seed (core/random.hpp).
// Not cryptographic.
#pragma once

#include <cstdint>
#include <string>

namespace hcsl {

std::uint64_t fnv1a64(const std::string& bytes, std::uint64_t seed = 14695981039346656037ull);
std::string hex64(std::uint64_t value);
// One SplitMix64 step without the state update: F(x + gamma), gamma = 0x9e3779b97f4a7c15,
// F(z) = z3 ^ (z3 >> 31) with z2 = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9 and
// z3 = (z2 ^ (z2 >> 27)) * 0x94d049bb133111eb (Steele, Lea and Flood 2014).
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
// A well-mixed 64-bit value from a seed and up to three stream indices (SplitMix64 finaliser);
// mix_seed(s, a, b, c) = F(F(F(F(s) ^ a) ^ b) ^ c) with F = splitmix64; the start of the Rng
// stream (s, a, b, c) (core/random.hpp), so that results do not depend on the thread count.
std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0,
                       std::uint64_t c = 0);

}  // namespace hcsl
