#include "spc/hadamard_pattern_operator.hpp"

#include <cmath>

#include "core/errors.hpp"
#include "nn/fwht.hpp"
#include "spc/fwht_parallel.hpp"

namespace hcsl::spc {

namespace {

// One N-long work array per thread, reused by every apply / adjoint (a PDHG run calls them
// thousands of times; a fresh 512 KiB vector each time went through mmap and page faults).
std::vector<double>& scratch(std::size_t n) {
  thread_local std::vector<double> work;
  work.resize(n);
  return work;
}

}  // namespace

HadamardPatternOperator::HadamardPatternOperator(std::vector<std::int64_t> column_map,
                                                 std::vector<std::int64_t> rows,
                                                 HadamardWeights weights)
    : m_map(std::move(column_map)), m_rows(std::move(rows)), m_weights(weights) {
  const auto n = static_cast<std::int64_t>(m_map.size());
  if (!nn::is_power_of_two(m_map.size()))
    throw ValueError("HadamardPatternOperator: N = " + std::to_string(n) +
                     " is not a power of two");
  std::vector<char> seen(m_map.size(), 0);
  for (auto j : m_map) {
    if (j < 0 || j >= n || seen[static_cast<std::size_t>(j)])
      throw ValueError("HadamardPatternOperator: the column map is not a permutation");
    seen[static_cast<std::size_t>(j)] = 1;
  }
  std::fill(seen.begin(), seen.end(), 0);
  for (auto r : m_rows) {
    if (r < 0 || r >= n || seen[static_cast<std::size_t>(r)])
      throw ValueError("HadamardPatternOperator: rows must be distinct and below N");
    seen[static_cast<std::size_t>(r)] = 1;
  }
}

void HadamardPatternOperator::apply(const recon::Vector& x, recon::Vector& y) const {
  if (x.size() != voxels())
    throw ValueError("HadamardPatternOperator::apply: x has the wrong size");
  const std::size_t n = m_map.size();
  std::vector<double>& w = scratch(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = x[m_map[i]];
  const double sum = m_weights == HadamardWeights::kZeroOne ? x.sum() : 0.0;
  fwht_parallel(w.data(), n);
  y.resize(measurements());
  for (std::size_t k = 0; k < m_rows.size(); ++k) {
    const double h = w[static_cast<std::size_t>(m_rows[k])];
    y[static_cast<Eigen::Index>(k)] = m_weights == HadamardWeights::kZeroOne ? 0.5 * (h + sum) : h;
  }
}

void HadamardPatternOperator::adjoint(const recon::Vector& y, recon::Vector& x) const {
  if (y.size() != measurements())
    throw ValueError("HadamardPatternOperator::adjoint: y has the wrong size");
  const std::size_t n = m_map.size();
  std::vector<double>& z = scratch(n);
  std::fill(z.begin(), z.end(), 0.0);
  for (std::size_t k = 0; k < m_rows.size(); ++k)
    z[static_cast<std::size_t>(m_rows[k])] = y[static_cast<Eigen::Index>(k)];
  fwht_parallel(z.data(), n);
  x.resize(voxels());
  if (m_weights == HadamardWeights::kZeroOne) {
    const double sum = y.sum();
    for (std::size_t i = 0; i < n; ++i) x[m_map[i]] = 0.5 * (z[i] + sum);
  } else {
    for (std::size_t i = 0; i < n; ++i) x[m_map[i]] = z[i];
  }
}

double HadamardPatternOperator::norm_estimate() const {
  if (m_weights == HadamardWeights::kPlusMinusOne)
    return m_rows.empty() ? 0.0 : std::sqrt(static_cast<double>(m_map.size()));
  return MeasurementOperator::norm_estimate();
}

recon::Vector HadamardPatternOperator::gram_diagonal() const {
  const auto m = static_cast<double>(m_rows.size());
  if (m_weights == HadamardWeights::kPlusMinusOne) return recon::Vector::Constant(voxels(), m);
  // column i of (H_sel + 1) / 2 has (M + sum_k H_{r_k, i}) / 2 ones
  const std::size_t n = m_map.size();
  std::vector<double> z(n, 0.0);
  for (auto r : m_rows) z[static_cast<std::size_t>(r)] = 1.0;
  nn::fwht(z.data(), n);
  recon::Vector d(voxels());
  for (std::size_t i = 0; i < n; ++i) d[m_map[i]] = 0.5 * (m + z[i]);
  return d;
}

std::size_t HadamardPatternOperator::memory_bytes() const {
  return (m_map.size() + m_rows.size()) * sizeof(std::int64_t);
}

}  // namespace hcsl::spc
