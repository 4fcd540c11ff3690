// FNV-1a 64-bit hash, used for provenance (which scene file produced a capture) and for
// deriving independent random streams from a seed. Not cryptographic.
#pragma once

#include <cstdint>
#include <string>

namespace hcsl {

std::uint64_t fnv1a64(const std::string& bytes, std::uint64_t seed = 14695981039346656037ull);
std::string hex64(std::uint64_t value);
// A well-mixed 64-bit value from a seed and up to three stream indices (SplitMix64 finaliser);
// used to seed one RNG per (frame, row) so that results do not depend on the thread count.
std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0,
                       std::uint64_t c = 0);

}  // namespace hcsl
