// Forward differences of a width x height image with Neumann boundaries (the difference across
// the last row or column is 0): c = [Dx x; Dy x], (Dx x)_{r,c} = x_{r,c+1} - x_{r,c},
// (Dy x)_{r,c} = x_{r+1,c} - x_{r,c}. Grouped in isotropic pairs, R(x) = sum sqrt(dx^2 + dy^2)
// is the isotropic total variation (Chambolle 2004). ||D||_2^2 <= 8.
#pragma once

#include "spc/image_transform.hpp"

namespace hcsl::spc {

class ImageGradient final : public ImageTransform {
 public:
  ImageGradient(int width, int height);
  Eigen::Index pixels() const override { return Eigen::Index{m_w} * m_h; }
  Eigen::Index coefficients() const override { return 2 * pixels(); }
  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& c) const override;
  void adjoint(const Eigen::VectorXd& c, Eigen::VectorXd& x) const override;
  double norm_bound() const override { return std::sqrt(8.0); }
  bool isotropic_pairs() const override { return true; }
  Eigen::VectorXd group_weights() const override { return Eigen::VectorXd::Ones(pixels()); }
  std::string name() const override { return "isotropic-tv"; }

 private:
  int m_w, m_h;
};

// The isotropic total variation sum_i sqrt(dx_i^2 + dy_i^2) of a row-major image.
double total_variation(const Eigen::VectorXd& x, int width, int height);

}  // namespace hcsl::spc
