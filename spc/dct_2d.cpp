#include "spc/dct_2d.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace hcsl::spc {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Eigen::MatrixXd dct2_matrix(int n) {
  Eigen::MatrixXd d(n, n);
  const double pi = std::acos(-1.0);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      d(k, j) = (k == 0 ? std::sqrt(1.0 / n) : std::sqrt(2.0 / n)) *
                std::cos(pi * (2.0 * j + 1.0) * k / (2.0 * n));
  return d;
}

Dct2d::Dct2d(int width, int height)
    : m_w(width), m_h(height), m_dw(dct2_matrix(width)), m_dh(dct2_matrix(height)) {
  if (width < 1 || height < 1) throw ValueError("Dct2d: empty image");
}

void Dct2d::apply(const Eigen::VectorXd& x, Eigen::VectorXd& c) const {
  if (x.size() != pixels()) throw ValueError("Dct2d::apply: x has the wrong size");
  c.resize(pixels());
  Eigen::Map<const RowMajorMatrix> X(x.data(), m_h, m_w);
  Eigen::Map<RowMajorMatrix> C(c.data(), m_h, m_w);
  C.noalias() = m_dh * X * m_dw.transpose();
}

void Dct2d::adjoint(const Eigen::VectorXd& c, Eigen::VectorXd& x) const {
  if (c.size() != pixels()) throw ValueError("Dct2d::adjoint: c has the wrong size");
  x.resize(pixels());
  Eigen::Map<const RowMajorMatrix> C(c.data(), m_h, m_w);
  Eigen::Map<RowMajorMatrix> X(x.data(), m_h, m_w);
  X.noalias() = m_dh.transpose() * C * m_dw;
}

Eigen::VectorXd Dct2d::group_weights() const {
  Eigen::VectorXd w = Eigen::VectorXd::Ones(pixels());
  w[0] = 0.0;
  return w;
}

}  // namespace hcsl::spc
