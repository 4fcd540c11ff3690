// The orthonormal 2-D Haar wavelet transform (Mallat layout, separable): each level replaces the
// current approximation block (h_l x w_l, top-left) by its row transform then column transform,
//   a = (x_{2i} + x_{2i+1}) / sqrt(2),  d = (x_{2i} - x_{2i+1}) / sqrt(2),
// approximations in the first half, details in the second. Levels continue while both block
// sides are even (and >= 2), up to max_levels. Orthonormal: L^T = L^{-1}, ||L||_2 = 1. The last
// approximation block is left unpenalised (weight 0).
#pragma once

#include "spc/image_transform.hpp"

namespace hcsl::spc {

class HaarWavelet final : public ImageTransform {
 public:
  HaarWavelet(int width, int height, int max_levels = 16);
  Eigen::Index pixels() const override { return Eigen::Index{m_w} * m_h; }
  Eigen::Index coefficients() const override { return pixels(); }
  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& c) const override;
  void adjoint(const Eigen::VectorXd& c, Eigen::VectorXd& x) const override;
  double norm_bound() const override { return 1.0; }
  bool orthonormal() const override { return true; }
  Eigen::VectorXd group_weights() const override;
  std::string name() const override { return "haar"; }
  int levels() const { return m_levels; }

 private:
  int m_w, m_h, m_levels = 0;
};

}  // namespace hcsl::spc
