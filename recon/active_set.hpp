// The Lawson-Hanson active-set method (Lawson & Hanson 1974, ch. 23) for the non-negative
// quadratic programme
//   min_x 1/2 x^T G x - b^T x   s.t.  x >= 0        (G = Phi^T Phi symmetric positive semidefinite)
// which is NNLS (b = Phi^T y) and the non-negative lasso (b = Phi^T y - mu w). One kernel serves
// both (recon/nnls.cpp, recon/nonneg_l1.cpp); the caller supplies the two problem-specific pieces:
//   descent(x)        the negative gradient b - G x (x is zero off the passive set),
//   solve_support(P)  the unconstrained minimiser on the support P (G_PP s = b_P, or the
//                     least-squares solution of Phi_P s = y), |P| entries in the order of P.
// Iteration: add the zero-set index of the largest descent component above `tolerance` to the
// passive set, solve on it, and when that solution is not positive step from x towards it until
// the first passive entry reaches zero (entries below 1e-15 max(1, |s|) count as zero) and drop
// it. A column that cannot enter (numerically dependent on the support) is excluded. Stops when
// no zero-set descent component exceeds `tolerance` (converged), or after 3 N + 10 outer steps.
// A `warm` support (e.g. the neighbouring row's) is tried first: when the solution on it is
// positive the iteration starts from it, so the result is the same optimum either way.
#pragma once

#include <functional>
#include <vector>

#include "recon/problem.hpp"

namespace hcsl::recon {

struct ActiveSetResult {
  Vector x;                  // N
  std::vector<int> support;  // passive set (indices with x > 0), increasing
  int iterations = 0;        // outer steps (indices added)
  bool converged = false;    // KKT: no zero-set descent component above the tolerance
};

struct ActiveSetProblem {
  Eigen::Index size = 0;  // N
  std::function<Vector(const Vector& x)> descent;
  std::function<Vector(const std::vector<int>& support)> solve_support;
};

ActiveSetResult solve_active_set(const ActiveSetProblem& problem, double tolerance,
                                 const std::vector<int>* warm = nullptr);

}  // namespace hcsl::recon
