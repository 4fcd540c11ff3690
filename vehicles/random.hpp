// A small counter-based random stream for the vehicle generator: every image, lap and texture
// gets its own stream from core/hash.hpp mix_seed, so results never depend on the thread count
// or on the standard library's distributions (which differ between implementations).
#pragma once

#include <cmath>
#include <cstdint>

#include "core/hash.hpp"

namespace hcsl::vehicles {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : m_seed(seed) {}
  std::uint64_t next_u64() { return mix_seed(m_seed, m_counter++); }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal (Box-Muller, one value per call).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

 private:
  std::uint64_t m_seed;
  std::uint64_t m_counter = 0;
};

}  // namespace hcsl::vehicles
