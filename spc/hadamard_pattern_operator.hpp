// SPC measurement with double-permuted Walsh-Hadamard patterns (nn/measurement.hpp), applied
// with the in-place FWHT (nn/fwht.hpp) in O(N log N); no N x N matrix is ever formed.
//   plus-minus-one:  y_k = (H x')_{r_k}                 (entries +-1; also what a complementary
//                                                        pair's difference measures)
//   zero-one:        y_k = ((H x')_{r_k} + sum x) / 2    (the DMD's 0/1 frame (H + 1) / 2)
// x' = P_c x: x'_i = x[column_map[i]], column_map the nn column permutation composed with the
// capture's pixel order, so that x is the row-major image. No 1/sqrt(N) scale: the patterns are
// the physical mirror weights. Adjoint: scatter y into the selected rows, one FWHT (H = H^T),
// un-permute (zero-one adds sum y / 2 to every pixel).
#pragma once

#include <cstdint>
#include <vector>

#include "recon/operator.hpp"

namespace hcsl::spc {

enum class HadamardWeights { kPlusMinusOne, kZeroOne };

class HadamardPatternOperator final : public recon::MeasurementOperator {
 public:
  // column_map: N entries, a permutation of 0..N-1; rows: M distinct natural-order rows < N.
  // N a power of two. Throws ValueError otherwise.
  HadamardPatternOperator(std::vector<std::int64_t> column_map, std::vector<std::int64_t> rows,
                          HadamardWeights weights);
  Eigen::Index measurements() const override { return static_cast<Eigen::Index>(m_rows.size()); }
  Eigen::Index voxels() const override { return static_cast<Eigen::Index>(m_map.size()); }
  Eigen::Index group_size() const override { return measurements(); }
  void apply(const recon::Vector& x, recon::Vector& y) const override;
  void adjoint(const recon::Vector& y, recon::Vector& x) const override;
  double norm_estimate() const override;  // exact sqrt(N) for plus-minus-one (orthogonal rows)
  recon::Vector gram_diagonal() const override;
  std::size_t memory_bytes() const override;

 private:
  std::vector<std::int64_t> m_map, m_rows;
  HadamardWeights m_weights;
};

}  // namespace hcsl::spc
