// Minimum-norm least squares (recon/least_squares.hpp).
#include <chrono>

#include "recon/least_squares.hpp"

namespace hcsl::recon {

Matrix solve_least_squares(const Matrix& phi, const Matrix& y, SolveReport* report) {
  auto start = std::chrono::steady_clock::now();
  // Complete orthogonal decomposition: the minimum-norm solution also for rank-deficient Phi
  // (M < N, duplicate or zero patterns); one factorisation serves every row.
  Eigen::CompleteOrthogonalDecomposition<Matrix> cod(phi);
  Matrix x = cod.solve(y);
  if (report) {
    report->solver = "least-squares";
    report->iterations = 1;
    report->rows = static_cast<int>(y.cols());
    report->rows_converged = report->rows;
    report->max_residual = (phi * x - y).colwise().norm().maxCoeff();
    report->objective = x.squaredNorm();
    report->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return x;
}

}  // namespace hcsl::recon
