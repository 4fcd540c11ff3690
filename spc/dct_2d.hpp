// The orthonormal 2-D DCT-II of a width x height image: C = D_h X D_w^T, X the image as an
// h x w matrix, D_n(k, j) = a_k cos(pi (2 j + 1) k / (2 n)), a_0 = sqrt(1/n), a_k = sqrt(2/n).
// Orthonormal (adjoint = inverse = DCT-III), ||L||_2 = 1. Applied as two dense products with
// the cached n x n matrices (O(w h (w + h)) per transform: exact, no FFT library; fine for the
// SPC image sizes, 0.07 GFLOP at 256 x 256). The DC coefficient is left unpenalised.
#pragma once

#include <Eigen/Core>

#include "spc/image_transform.hpp"

namespace hcsl::spc {

// The n x n orthonormal DCT-II matrix D_n.
Eigen::MatrixXd dct2_matrix(int n);

class Dct2d final : public ImageTransform {
 public:
  Dct2d(int width, int height);
  Eigen::Index pixels() const override { return Eigen::Index{m_w} * m_h; }
  Eigen::Index coefficients() const override { return pixels(); }
  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& c) const override;
  void adjoint(const Eigen::VectorXd& c, Eigen::VectorXd& x) const override;
  double norm_bound() const override { return 1.0; }
  bool orthonormal() const override { return true; }
  Eigen::VectorXd group_weights() const override;
  std::string name() const override { return "dct"; }

 private:
  int m_w, m_h;
  Eigen::MatrixXd m_dw, m_dh;
};

}  // namespace hcsl::spc
