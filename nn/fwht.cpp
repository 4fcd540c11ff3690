#include "nn/fwht.hpp"

#include <string>

#include "core/errors.hpp"

namespace hcsl::nn {

bool is_power_of_two(std::size_t n) {
  return n != 0 && (n & (n - 1)) == 0;
}

std::size_t next_power_of_two(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

namespace {

// Stages 1 and 2 fused (radix 4): a 4-point transform on each group of four.
template <typename T>
[[gnu::always_inline]] inline void radix4_first(T* __restrict x, std::size_t n) {
  for (std::size_t i = 0; i < n; i += 4) {
    T a = x[i], b = x[i + 1], c = x[i + 2], d = x[i + 3];
    T s0 = a + b, d0 = a - b, s1 = c + d, d1 = c - d;
    x[i] = s0 + s1;
    x[i + 1] = d0 + d1;
    x[i + 2] = s0 - s1;
    x[i + 3] = d0 - d1;
  }
}

// Two butterfly stages of spans h and 2h fused (radix 4): reads and writes each element once
// per two stages. The inner j loop is contiguous and vectorises.
template <typename T>
[[gnu::always_inline]] inline void radix4_stage(T* __restrict x, std::size_t n, std::size_t h) {
  for (std::size_t i = 0; i < n; i += 4 * h) {
    T* __restrict p0 = x + i;
    T* __restrict p1 = p0 + h;
    T* __restrict p2 = p1 + h;
    T* __restrict p3 = p2 + h;
    for (std::size_t j = 0; j < h; ++j) {
      T a = p0[j], b = p1[j], c = p2[j], d = p3[j];
      T s0 = a + b, d0 = a - b, s1 = c + d, d1 = c - d;
      p0[j] = s0 + s1;
      p1[j] = d0 + d1;
      p2[j] = s0 - s1;
      p3[j] = d0 - d1;
    }
  }
}

template <typename T>
[[gnu::always_inline]] inline void radix2_stage(T* __restrict x, std::size_t n, std::size_t h) {
  for (std::size_t i = 0; i < n; i += 2 * h) {
    T* __restrict p0 = x + i;
    T* __restrict p1 = p0 + h;
    for (std::size_t j = 0; j < h; ++j) {
      T a = p0[j], b = p1[j];
      p0[j] = a + b;
      p1[j] = a - b;
    }
  }
}

// Transform of a block of length n (a power of two), stage spans h = 1 .. n/2.
template <typename T>
[[gnu::always_inline]] inline void fwht_block(T* x, std::size_t n) {
  if (n == 1) return;
  if (n == 2) {
    radix2_stage(x, n, 1);
    return;
  }
  radix4_first(x, n);
  std::size_t h = 4;
  for (; 4 * h <= n; h *= 4) radix4_stage(x, n, h);
  if (h < n) radix2_stage(x, n, h);
}

template <typename T>
[[gnu::always_inline]] inline void fwht_impl(T* x, std::size_t n) {
  if (!is_power_of_two(n))
    throw ValueError("fwht: the length must be a power of two, got " + std::to_string(n));
  // Blocking: the stages with span < kBlock stay inside blocks of kBlock elements (L1-sized),
  // done block by block; the remaining large-span stages then sweep the whole array.
  constexpr std::size_t kBlock = 2048;
  if (n <= kBlock) {
    fwht_block(x, n);
    return;
  }
  for (std::size_t b = 0; b < n; b += kBlock) fwht_block(x + b, kBlock);
  std::size_t h = kBlock;
  for (; 4 * h <= n; h *= 4) radix4_stage(x, n, h);
  if (h < n) radix2_stage(x, n, h);
}

}  // namespace

// An AVX2 clone chosen at run time where the CPU has it (4 doubles / 8 floats per butterfly
// instruction instead of SSE2's 2 / 4); the helpers above are inlined into each clone.
__attribute__((target_clones("avx2", "default"))) void fwht(double* x, std::size_t n) {
  fwht_impl(x, n);
}
__attribute__((target_clones("avx2", "default"))) void fwht(float* x, std::size_t n) {
  fwht_impl(x, n);
}

}  // namespace hcsl::nn
