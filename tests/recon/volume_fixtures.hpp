// Small helpers the whole-volume solver tests share: seeded Bernoulli(0.5) stripe codes, sparse
// non-negative rows, and a matrix flattened column by column (recon's y[m + M r] layout).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "recon/operator.hpp"

namespace hcsl::test {

// m codes of n stripes, each stripe on with probability 0.5.
inline std::vector<std::vector<std::uint8_t>> bernoulli_codes(int m, int n, std::mt19937& rng) {
  std::bernoulli_distribution bit(0.5);
  std::vector<std::vector<std::uint8_t>> codes(m, std::vector<std::uint8_t>(n));
  for (auto& c : codes)
    for (auto& b : c) b = bit(rng);
  return codes;
}

// Sparse non-negative rows: `k` non-zeros of value in [0.5, 1.5] per row (nx x rows).
inline recon::Matrix sparse_rows(int nx, int rows, int k, std::mt19937& rng) {
  recon::Matrix x = recon::Matrix::Zero(nx, rows);
  std::uniform_int_distribution<int> at(0, nx - 1);
  std::uniform_real_distribution<double> value(0.5, 1.5);
  for (int r = 0; r < rows; ++r)
    for (int j = 0; j < k; ++j) x(at(rng), r) = value(rng);
  return x;
}

inline recon::Vector flat(const recon::Matrix& m) {
  return Eigen::Map<const recon::Vector>(m.data(), m.size());
}

}  // namespace hcsl::test
