#include "spc/fwht_parallel.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>

#include "nn/fwht.hpp"

namespace hcsl::spc {

namespace {

// Elements [begin, end) of the butterfly positions of one fused radix-4 pass (spans h and 2h) or
// of one radix-2 pass (span h): position t runs over the n / 4 (n / 2) first-quarter (first-half)
// indices, t -> group i = t / h, offset j = t % h.
__attribute__((target_clones("avx2", "default"))) void radix4_range(double* __restrict x,
                                                                    std::size_t h,
                                                                    std::size_t begin,
                                                                    std::size_t end) {
  while (begin < end) {
    const std::size_t group = begin / h, j0 = begin % h;
    const std::size_t j1 = std::min(h, j0 + (end - begin));
    double* __restrict p0 = x + group * 4 * h;
    double* __restrict p1 = p0 + h;
    double* __restrict p2 = p1 + h;
    double* __restrict p3 = p2 + h;
    for (std::size_t j = j0; j < j1; ++j) {
      const double a = p0[j], b = p1[j], c = p2[j], d = p3[j];
      const double s0 = a + b, d0 = a - b, s1 = c + d, d1 = c - d;
      p0[j] = s0 + s1;
      p1[j] = d0 + d1;
      p2[j] = s0 - s1;
      p3[j] = d0 - d1;
    }
    begin += j1 - j0;
  }
}

__attribute__((target_clones("avx2", "default"))) void radix2_range(double* __restrict x,
                                                                    std::size_t h,
                                                                    std::size_t begin,
                                                                    std::size_t end) {
  while (begin < end) {
    const std::size_t group = begin / h, j0 = begin % h;
    const std::size_t j1 = std::min(h, j0 + (end - begin));
    double* __restrict p0 = x + group * 2 * h;
    double* __restrict p1 = p0 + h;
    for (std::size_t j = j0; j < j1; ++j) {
      const double a = p0[j], b = p1[j];
      p0[j] = a + b;
      p1[j] = a - b;
    }
    begin += j1 - j0;
  }
}

}  // namespace

void fwht_parallel(double* x, std::size_t n) {
  if (n < kFwhtParallelMin || !nn::is_power_of_two(n)) {
    nn::fwht(x, n);  // also the error for a length that is not a power of two
    return;
  }
  constexpr std::size_t kChunk = 4096;  // butterfly positions per task
  // Isolated: while this thread waits for the chunks it runs none of an outer loop's tasks (a
  // caller's per-thread work array stays its own).
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n / kFwhtBlock),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t b = r.begin(); b < r.end(); ++b)
                          nn::fwht(x + b * kFwhtBlock, kFwhtBlock);
                      });
    std::size_t h = kFwhtBlock;
    for (; 4 * h <= n; h *= 4)
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n / 4, kChunk),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          radix4_range(x, h, r.begin(), r.end());
                        });
    if (h < n)
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n / 2, kChunk),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          radix2_range(x, h, r.begin(), r.end());
                        });
  });
}

}  // namespace hcsl::spc
