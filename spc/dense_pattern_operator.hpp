// SPC measurement with arbitrary patterns: y = P x, P a dense K x N matrix (K patterns, N image
// pixels in row-major order, j = row * width + col). Apply and adjoint are one GEMV each
// (Eigen). For patterns with structure use spc/hadamard_pattern_operator.hpp instead.
#pragma once

#include "recon/operator.hpp"

namespace hcsl::spc {

class DensePatternOperator final : public recon::MeasurementOperator {
 public:
  explicit DensePatternOperator(Eigen::MatrixXd patterns);
  Eigen::Index measurements() const override { return m_p.rows(); }
  Eigen::Index voxels() const override { return m_p.cols(); }
  Eigen::Index group_size() const override { return m_p.rows(); }
  void apply(const recon::Vector& x, recon::Vector& y) const override;
  void adjoint(const recon::Vector& y, recon::Vector& x) const override;
  recon::Vector gram_diagonal() const override;
  std::size_t memory_bytes() const override;
  const Eigen::MatrixXd& patterns() const { return m_p; }

 private:
  Eigen::MatrixXd m_p;
};

}  // namespace hcsl::spc
