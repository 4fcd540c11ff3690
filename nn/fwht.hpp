// In-place fast Walsh-Hadamard transform: x <- H x with H the n x n Sylvester-Hadamard matrix
// (natural order, entries +-1, H_{ij} = (-1)^popcount(i & j)), unnormalised. O(n log n) adds,
// no n x n matrix. n must be a power of two (checked).
#pragma once

#include <cstddef>

namespace hcsl::nn {

bool is_power_of_two(std::size_t n);
// Smallest power of two >= n (n >= 1).
std::size_t next_power_of_two(std::size_t n);

// x[0..n) <- H x[0..n). Throws ValueError when n is not a power of two. Single-threaded; the
// butterflies are written so that the compiler vectorises them, and the small stages run on
// cache-sized blocks first (see fwht.cpp).
void fwht(double* x, std::size_t n);
void fwht(float* x, std::size_t n);

}  // namespace hcsl::nn
