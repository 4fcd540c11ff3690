// The 2-D Cohen-Daubechies-Feauveau 9/7 biorthogonal wavelet transform (the JPEG 2000 lossy /
// FBI WSQ wavelet), by lifting (Daubechies & Sweldens 1998), with whole-sample symmetric
// boundary extension (x_{-k} = x_k, x_{n-1+k} = x_{n-1-k}). One 1-D level on an even-length
// line, s_i = x_{2i}, d_i = x_{2i+1}, m = n / 2:
//   d_i += alpha (s_i + s_{i+1}),  s_i += beta (d_{i-1} + d_i),
//   d_i += gamma (s_i + s_{i+1}),  s_i += delta (d_{i-1} + d_i),   s_i *= zeta, d_i /= zeta
// (s_m -> s_{m-1} and d_{-1} -> d_0: the symmetric extension), approximations s in the first
// half of the line, details d in the second (Mallat layout). alpha = -1.586134342059924,
// beta = -0.052980118572961, gamma = 0.882911075530934, delta = 0.443506852043971, zeta =
// 1.149604398860241: the analysis filters are then the published 9-tap lowpass (DC gain sqrt 2:
// 0.852698679009403, 0.377402855612654, -0.110624404418423, -0.023849465019380,
// 0.037828455506995) and 7-tap highpass (0.788485616405664, -0.418092273222212,
// -0.040689417609558, 0.064538882628938), as pywt's bior4.4.
// 2-D: each level transforms the current approximation block (top-left) by rows, then columns,
// as spc/haar_wavelet.hpp does. Levels continue while both block sides are even and at least 8
// (the coarsest approximation at least 4 x 4; one level at least when both sides are even),
// up to max_levels; the coarsest approximation is left unpenalised (weight 0).
// Biorthogonal, not orthonormal: apply() is the analysis W, adjoint() its transpose W^T (the
// lifting steps transposed in reverse order; what PDHG needs), inverse() the synthesis W^-1
// (the lifting steps undone: perfect reconstruction). norm_bound() is ||W||_2 by 60 power
// iterations on W^T W from a seeded start, times 1.02 (e.g. 1.805 for 32 x 32, 3 levels).
#pragma once

#include "spc/image_transform.hpp"

namespace hcsl::spc {

class Cdf97Wavelet final : public ImageTransform {
 public:
  Cdf97Wavelet(int width, int height, int max_levels = 16);
  Eigen::Index pixels() const override { return Eigen::Index{m_w} * m_h; }
  Eigen::Index coefficients() const override { return pixels(); }
  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& c) const override;
  void adjoint(const Eigen::VectorXd& c, Eigen::VectorXd& x) const override;
  void inverse(const Eigen::VectorXd& c, Eigen::VectorXd& x) const;  // x = W^-1 c
  double norm_bound() const override { return m_norm_bound; }
  Eigen::VectorXd group_weights() const override;
  std::string name() const override { return "cdf97"; }
  int levels() const { return m_levels; }

 private:
  int m_w, m_h, m_levels = 0;
  double m_norm_bound = 1.0;
};

}  // namespace hcsl::spc
