// The in-place fast Walsh-Hadamard transform of nn/fwht.hpp, x <- H x (H the n x n natural-order
// Sylvester-Hadamard matrix, H_ij = (-1)^popcount(i & j), unnormalised), spread over TBB threads
// for large n. The butterfly stages run in the order nn::fwht runs them (spans 1, 2, 4, .., n/2;
// a fused pair of stages rounds exactly as the two stages do), so the result is bit-identical to
// nn::fwht for any thread count: the blocks of kFwhtBlock elements (every stage of span <
// kFwhtBlock) are transformed by nn::fwht each, in parallel, and the stages of larger span sweep
// the array in parallel chunks. Below kFwhtParallelMin elements it is nn::fwht itself: on the
// shared 2-core machine (load ~8.5) the threaded transform was slower than nn::fwht at 2^16 and
// 2^18 (0.74x, 0.71x; bench/spc_bench; at load 4: 0.56x at 2^20, 1.02x at 2^22), so only
// transforms of 2^20 and more are split.
#pragma once

#include <cstddef>

namespace hcsl::spc {

inline constexpr std::size_t kFwhtBlock = 2048;            // elements (16 KiB of doubles)
inline constexpr std::size_t kFwhtParallelMin = 1u << 20;  // smaller: single-threaded

// x[0..n) <- H x[0..n). Throws ValueError when n is not a power of two.
void fwht_parallel(double* x, std::size_t n);

}  // namespace hcsl::spc
