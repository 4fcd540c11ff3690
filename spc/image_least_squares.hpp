// Minimum-norm least squares for an SPC operator, x = pinv(A) y, by CGLS (conjugate gradients
// on A^T A x = A^T y from x = 0: the iterates stay in range(A^T), so the limit is the
// minimum-norm solution also when K < N). Stops when ||A^T (y - A x)|| <= tolerance ||A^T y||
// or after max_iterations. Never forms A^T A.
#pragma once

#include <Eigen/Core>

#include "recon/operator.hpp"

namespace hcsl::spc {

struct CglsReport {
  int iterations = 0;
  double seconds = 0.0;
  double relative_normal_residual = 0.0;  // ||A^T r|| / ||A^T y||
  double data_residual = 0.0;             // ||A x - y||
  bool converged = false;
};

Eigen::VectorXd solve_least_squares_cgls(const recon::MeasurementOperator& a,
                                         const Eigen::VectorXd& y, double tolerance = 1e-10,
                                         int max_iterations = 2000, CglsReport* report = nullptr);

}  // namespace hcsl::spc
