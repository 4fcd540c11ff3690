// A linear map L from an image (width x height, row-major, x[r * width + c]) to coefficients c
// whose L1 (or isotropic L2,1) norm is the regulariser of spc/image_pdhg.hpp:
//   R(x) = sum_g w_g ||(L x)_g||_2,  groups g of one coefficient (L1) or of two coefficients
//   (c_i, c_{i + G}) with G = coefficients / 2 (isotropic 2-D TV: the x and y differences).
// Implementations: spc/image_gradient.hpp (TV), spc/haar_wavelet.hpp, spc/dct_2d.hpp.
#pragma once

#include <Eigen/Core>
#include <string>

namespace hcsl::spc {

class ImageTransform {
 public:
  virtual ~ImageTransform() = default;
  virtual Eigen::Index pixels() const = 0;
  virtual Eigen::Index coefficients() const = 0;
  virtual void apply(const Eigen::VectorXd& x, Eigen::VectorXd& c) const = 0;    // c = L x
  virtual void adjoint(const Eigen::VectorXd& c, Eigen::VectorXd& x) const = 0;  // x = L^T c
  virtual double norm_bound() const = 0;                                         // >= ||L||_2
  virtual bool isotropic_pairs() const { return false; }  // groups (c_i, c_{i+G})
  virtual bool orthonormal() const { return false; }      // L^T = L^-1 (Haar, DCT)
  // Weight of each group (coefficients(), or coefficients() / 2 when isotropic_pairs): 0 leaves
  // a coefficient unpenalised (the coarsest wavelet approximation, the DCT's DC term).
  virtual Eigen::VectorXd group_weights() const = 0;
  virtual std::string name() const = 0;
};

}  // namespace hcsl::spc
