#include "spc/dense_pattern_operator.hpp"

#include "core/errors.hpp"

namespace hcsl::spc {

DensePatternOperator::DensePatternOperator(Eigen::MatrixXd patterns) : m_p(std::move(patterns)) {}

void DensePatternOperator::apply(const recon::Vector& x, recon::Vector& y) const {
  if (x.size() != m_p.cols()) throw ValueError("DensePatternOperator::apply: x has the wrong size");
  y.noalias() = m_p * x;
}

void DensePatternOperator::adjoint(const recon::Vector& y, recon::Vector& x) const {
  if (y.size() != m_p.rows())
    throw ValueError("DensePatternOperator::adjoint: y has the wrong size");
  x.noalias() = m_p.transpose() * y;
}

recon::Vector DensePatternOperator::gram_diagonal() const {
  return m_p.colwise().squaredNorm().transpose();
}

std::size_t DensePatternOperator::memory_bytes() const {
  return static_cast<std::size_t>(m_p.size()) * sizeof(double);
}

}  // namespace hcsl::spc
