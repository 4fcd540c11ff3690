// Lawson-Hanson non-negative least squares for one row, shared by solve_nnls and the
// non-negative L1 solver (which certifies the NNLS solution as the L1 optimum when it can).
#pragma once

#include <vector>

#include "recon/problem.hpp"

namespace hcsl::recon {

struct ActiveSetResult {
  Vector x;                // N
  std::vector<int> support;  // passive set (indices with x > 0), increasing
  double residual = 0.0;   // ||Phi x - y||_2
  int iterations = 0;
  bool converged = false;  // KKT: max over the active set of Phi^T (y - Phi x) <= tolerance
};

// min ||Phi x - y||_2 s.t. x >= 0 (Lawson & Hanson 1974, ch. 23). Stops when the largest
// gradient component over the zero set is <= gradient_tolerance, or after 3 N outer steps.
// Subproblems are solved by a complete orthogonal decomposition of Phi restricted to the
// support, so dependent columns (duplicate stripes) do not break it.
// `warm` (optional): a support to try first (e.g. the neighbouring row's); it is accepted only
// when the least-squares solution on it is positive and satisfies the same KKT test, so the
// result is the NNLS solution either way.
ActiveSetResult nnls_row(const Matrix& phi, const Vector& y, double gradient_tolerance,
                         const std::vector<int>* warm = nullptr);

// Lagrange multipliers certifying x (support S, Phi x = y) as optimal for
// min w^T x s.t. Phi x = y, x >= 0: lambda = min-norm solution of Phi_S^T lambda = w_S; returns
// min_i (w - Phi^T lambda)_i over i not in S (>= -tolerance means optimal) and writes lambda.
double l1_certificate(const Matrix& phi, const std::vector<int>& support, const Vector& w,
                      Vector& lambda);

}  // namespace hcsl::recon
